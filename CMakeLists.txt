cmake_minimum_required(VERSION 3.16)
# C is needed: ITK's config runs FindHDF5 and VTK's needs MPI's C target.
project(xsect VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(XSECT_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(XSECT_BUILD_TESTS "Build the tests" ON)
option(XSECT_BUILD_BENCHMARKS "Build the benchmark tool xsect_bench (one small file: on by default so it cannot rot)" ON)

add_compile_options(-Wall -Wextra)
if(XSECT_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()

include(cmake/xsect_dependencies.cmake)
include(cmake/xsect_testing.cmake)

set(XSECT_TESTDATA ${CMAKE_SOURCE_DIR}/testdata)
# The team's shared real data (../shared/data beside the checkout; tests that need it skip,
# saying so, when it is absent). -DXSECT_SHARED_DATA=DIR points a clone elsewhere at it.
get_filename_component(XSECT_SHARED_DATA_DEFAULT ${CMAKE_SOURCE_DIR}/../shared/data ABSOLUTE)
set(XSECT_SHARED_DATA ${XSECT_SHARED_DATA_DEFAULT} CACHE PATH "folder of the shared real data (INDEX.md)")

# Dependencies flow one way: common -> sections -> ingest -> core -> meshing -> io -> eval.
add_subdirectory(modules/common)
add_subdirectory(modules/sections)
add_subdirectory(modules/meshing)
add_subdirectory(modules/io)
add_subdirectory(modules/eval)
add_subdirectory(modules/render)
foreach(m core ingest fairing)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/modules/${m}/CMakeLists.txt)
    add_subdirectory(modules/${m})
  endif()
endforeach()
add_subdirectory(tools)
if(XSECT_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
