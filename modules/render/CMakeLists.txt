# xsect::render — offscreen pictures of label surfaces and sections (VTK in src/ only).
# A shared library beside the xsect executable: the CLI loads it at run time for
# `xsect render` only (render.h), so no other command pays for VTK's rendering stack.
xsect_add_module(render SHARED PUBLIC_LIBS xsect::meshing PRIVATE_LIBS ${VTK_LIBRARIES})
vtk_module_autoinit(TARGETS xsect_render MODULES ${VTK_LIBRARIES})
set_target_properties(xsect_render PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tools)
