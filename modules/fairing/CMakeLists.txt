# xsect::fairing — DESIGN.md §3 step 7: remesh and smooth the interface mesh as one
# non-manifold mesh. CGAL stays in two private TUs (constraints.cpp: Epeck section tests;
# guard.cpp: exact intersection predicates).
xsect_add_module(fairing PUBLIC_LIBS xsect::meshing xsect::sections PRIVATE_LIBS CGAL::CGAL)
