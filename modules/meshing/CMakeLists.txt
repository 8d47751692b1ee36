# xsect::meshing — interface mesh and per-label surfaces (plain types); exact soup defects
# (CGAL Epeck, in src/soup_defects.cpp only); the thread pool of parallel_for (src/parallel.cpp).
xsect_add_module(meshing PUBLIC_LIBS xsect::sections PRIVATE_LIBS CGAL::CGAL Threads::Threads)
