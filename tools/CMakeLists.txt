# The xsect CLI. Every subcommand is a file cmd_<name>.cpp that registers itself
# (tools/xsect/command.h); each is a thin binding of a module's options struct.
file(GLOB XSECT_CMD_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/xsect/cmd_*.cpp)
add_executable(xsect xsect/main.cpp ${XSECT_CMD_SOURCES})
target_include_directories(xsect PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(xsect PRIVATE CLI11::CLI11 nlohmann_json::nlohmann_json
  xsect::sections xsect::meshing xsect::io xsect::eval xsect::allocator ${CMAKE_DL_LIBS}
  $<$<TARGET_EXISTS:xsect_core>:xsect_core>
  $<$<TARGET_EXISTS:xsect_ingest>:xsect_ingest>
  $<$<TARGET_EXISTS:xsect_fairing>:xsect_fairing>)
target_compile_definitions(xsect PRIVATE XSECT_VERSION="${PROJECT_VERSION}")
# The render module is not linked: `xsect render` loads libxsect_render.so from the
# executable's directory (cmd_render.cpp); building xsect builds it.
target_include_directories(xsect PRIVATE $<TARGET_PROPERTY:xsect_render,INTERFACE_INCLUDE_DIRECTORIES>)
add_dependencies(xsect xsect_render)
# Timing tool of the core (docs/core-performance.md); -DXSECT_BUILD_BENCHMARKS=OFF skips it.
if(XSECT_BUILD_BENCHMARKS AND TARGET xsect_core)
  add_executable(xsect_bench xsect_bench/main.cpp)
  target_link_libraries(xsect_bench PRIVATE xsect_core xsect::sections xsect::eval xsect::allocator)
endif()
