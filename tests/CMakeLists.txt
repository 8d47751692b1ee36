# One gtest binary per module: tests/<module>/*_test.cpp -> test_xsect_<module>.
# Tests that take long get the ctest label `slow` (set_tests_properties in the module dir).
foreach(m sections meshing io eval render core ingest fairing cli)
  file(GLOB T CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${m}/*_test.cpp)
  if(T)
    set(libs xsect::sections xsect::meshing xsect::io xsect::eval nlohmann_json::nlohmann_json)
    foreach(opt core ingest fairing)
      if(TARGET xsect_${opt})
        list(APPEND libs xsect_${opt})
      endif()
    endforeach()
    xsect_add_module_tests(${m} SOURCES ${T} LIBS ${libs})
    target_include_directories(test_xsect_${m} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
    add_dependencies(test_xsect_${m} xsect)
  endif()
endforeach()
# White-box tests of the core's private stages (hand-made pieces) need its private headers
# and CGAL's flags (-frounding-math).
if(TARGET test_xsect_core)
  target_include_directories(test_xsect_core PRIVATE ${CMAKE_SOURCE_DIR}/modules/core/src)
  target_link_libraries(test_xsect_core PRIVATE CGAL::CGAL Threads::Threads)
endif()
if(TARGET test_xsect_render)
  target_link_libraries(test_xsect_render PRIVATE ${VTK_LIBRARIES})  # vtkPNGReader in the test
endif()
# Slow core tests (SLOW_* skip unless XSECT_SLOW is set): `ctest -L slow`.
if(TARGET test_xsect_core)
  add_test(NAME core_slow COMMAND test_xsect_core --gtest_filter=*SLOW_*)
  set_tests_properties(core_slow PROPERTIES LABELS slow ENVIRONMENT XSECT_SLOW=1 TIMEOUT 3600)
endif()
