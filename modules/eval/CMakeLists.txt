# xsect::eval — output validation (closed, oriented, no self-intersection, no overlap,
# interpolation), synthetic phantoms with ground truth, accuracy metrics. CGAL in src/ only.
xsect_add_module(eval PUBLIC_LIBS xsect::meshing xsect::io
                 PRIVATE_LIBS nlohmann_json::nlohmann_json CGAL::CGAL)
