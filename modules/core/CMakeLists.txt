# xsect::core — fronts, exact minimization diagram, label cells, interfaces, conforming mesh.
# CGAL only here, in a few .cpp files (compile cost, LIBRARY-NOTES.md).
xsect_add_module(core PUBLIC_LIBS xsect::sections xsect::meshing
                 PRIVATE_LIBS CGAL::CGAL Threads::Threads)
