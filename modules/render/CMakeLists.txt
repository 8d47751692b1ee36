# xsect::render — offscreen pictures of label surfaces and sections (VTK in src/ only).
xsect_add_module(render PUBLIC_LIBS xsect::meshing PRIVATE_LIBS ${VTK_LIBRARIES})
vtk_module_autoinit(TARGETS xsect_render MODULES ${VTK_LIBRARIES})
