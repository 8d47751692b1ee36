# xsect_add_module_tests(<module> SOURCES a.cpp b.cpp [LIBS ...])
# -> one gtest binary test_xsect_<module>, tests discovered into ctest with label <module>.
function(xsect_add_module_tests module)
  cmake_parse_arguments(T "" "" "SOURCES;LIBS" ${ARGN})
  if(NOT XSECT_BUILD_TESTS)
    return()
  endif()
  add_executable(test_xsect_${module} ${T_SOURCES})
  target_link_libraries(test_xsect_${module} PRIVATE ${T_LIBS} GTest::gtest_main xsect::allocator)
  target_compile_definitions(test_xsect_${module} PRIVATE
    XSECT_TESTDATA="${XSECT_TESTDATA}" XSECT_SHARED_DATA="${XSECT_SHARED_DATA}"
    XSECT_CLI="$<TARGET_FILE:xsect>")
  include(GoogleTest)
  gtest_discover_tests(test_xsect_${module} PROPERTIES LABELS ${module} DISCOVERY_TIMEOUT 60)
endfunction()

# xsect_add_module(<name> [SHARED] PUBLIC_LIBS ... PRIVATE_LIBS ...): library xsect_<name> from
# src/*.cpp (alias xsect::<name>), public headers in include/. Heavy dependencies go PRIVATE.
# SHARED: a shared library (the render module, which the CLI loads at run time).
function(xsect_add_module name)
  cmake_parse_arguments(M "SHARED" "" "PUBLIC_LIBS;PRIVATE_LIBS" ${ARGN})
  file(GLOB SRC CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
  if(SRC)
    if(M_SHARED)
      add_library(xsect_${name} SHARED ${SRC})
    else()
      add_library(xsect_${name} ${SRC})
    endif()
    target_include_directories(xsect_${name} PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
                               PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
    target_link_libraries(xsect_${name} PUBLIC ${M_PUBLIC_LIBS} PRIVATE ${M_PRIVATE_LIBS})
  else()  # module not started yet: headers only
    add_library(xsect_${name} INTERFACE)
    target_include_directories(xsect_${name} INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/include)
    target_link_libraries(xsect_${name} INTERFACE ${M_PUBLIC_LIBS})
  endif()
  add_library(xsect::${name} ALIAS xsect_${name})
endfunction()
