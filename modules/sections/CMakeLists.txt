# xsect::sections — the sections model, its formats (JSON v1, CSL, .contour) and input
# validation. CGAL only in src/ (exact polygon checks).
xsect_add_module(sections PUBLIC_LIBS xsect::common
                 PRIVATE_LIBS nlohmann_json::nlohmann_json CGAL::CGAL)
