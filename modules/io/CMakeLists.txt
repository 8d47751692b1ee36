# xsect::io — writing and reading meshes (VTP, STL, PLY, OBJ) and report.json. VTK in src/ only.
xsect_add_module(io PUBLIC_LIBS xsect::meshing
                 PRIVATE_LIBS nlohmann_json::nlohmann_json ${VTK_LIBRARIES})
if(TARGET xsect_io AND NOT "${VTK_LIBRARIES}" STREQUAL "")
  get_target_property(_t xsect_io TYPE)
  if(NOT _t STREQUAL "INTERFACE_LIBRARY")
    vtk_module_autoinit(TARGETS xsect_io MODULES ${VTK_LIBRARIES})
  endif()
endif()
