# xsect::common — plain geometry types, the two error kinds, progress reporting. Header only.
add_library(xsect_common INTERFACE)
add_library(xsect::common ALIAS xsect_common)
target_include_directories(xsect_common INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_compile_features(xsect_common INTERFACE cxx_std_17)
