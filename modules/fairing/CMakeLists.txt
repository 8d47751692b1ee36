# xsect::fairing — DESIGN.md §3 step 7: remesh and smooth the interface mesh as one
# non-manifold mesh. CGAL stays in one private TU (constraints.cpp: Epeck section tests);
# the validity guard is meshing::find_soup_defects_of (the validator's predicate) and the
# nesting guard (nesting.cpp: Epick predicates, a closed piece keeps its side); Eigen
# (volume.cpp) solves the small per-label volume system; the target surface (target.cpp)
# rasterises the exact partition with meshing::rasterize_labels (exact, CGAL inside meshing).
xsect_add_module(fairing PUBLIC_LIBS xsect::meshing xsect::sections PRIVATE_LIBS CGAL::CGAL Eigen3::Eigen)
