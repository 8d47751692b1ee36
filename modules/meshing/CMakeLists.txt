# xsect::meshing — interface mesh and per-label surfaces (plain types).
xsect_add_module(meshing PUBLIC_LIBS xsect::sections)
