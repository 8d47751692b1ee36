# All dependencies are Debian 12 packages (scripts/install-deps.sh installs them).
find_package(nlohmann_json 3 REQUIRED)
find_package(CGAL 5.5 REQUIRED)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)  # libeigen3-dev (modules/fairing: volume correction)
find_package(Threads REQUIRED)
find_package(MPI COMPONENTS C QUIET)   # VTK's config needs MPI's C target
find_package(VTK 9.1 REQUIRED COMPONENTS
  CommonCore CommonDataModel FiltersCore FiltersGeneral FiltersSources
  IOXML IOPLY IOGeometry IOImage RenderingCore RenderingOpenGL2 InteractionStyle
  RenderingFreeType RenderingAnnotation)
find_package(CLI11 QUIET CONFIG)
if(NOT TARGET CLI11::CLI11)
  find_path(CLI11_INCLUDE_DIR CLI/CLI.hpp REQUIRED)
  add_library(CLI11::CLI11 INTERFACE IMPORTED)
  set_target_properties(CLI11::CLI11 PROPERTIES INTERFACE_INCLUDE_DIRECTORIES ${CLI11_INCLUDE_DIR})
endif()
if(XSECT_BUILD_TESTS)
  find_package(GTest REQUIRED)
endif()
# ITK: label images and volumes (modules/ingest only, linked PRIVATE). ITK and CGAL must
# never meet in one translation unit (LIBRARY-NOTES.md: bundled Eigen clash).
# include(${ITK_USE_FILE}) is done in modules/ingest/CMakeLists.txt, NOT here: it adds ITK's
# include directories (with its bundled Eigen) to every target of the directory it runs in.
find_package(ITK 5.2 REQUIRED COMPONENTS ITKCommon ITKIOImageBase ITKIONIFTI ITKIONRRD
  ITKIOMeta ITKIOPNG)

# Memory allocator of the executables (xsect, xsect_bench, the test binaries). The exact
# core allocates and frees millions of small blocks (lazy-kernel nodes, GMP limbs, cell
# vectors): glibc's malloc took ~20% of a reconstruction in profiles, and linking jemalloc
# (Debian's libjemalloc-dev) cut the CPU time of the fan phantom by ~25% and of the oblique
# one by ~20% (docs/core-performance.md, "Allocator"). We use it rather than pooling
# allocators of our own. -DXSECT_ALLOCATOR=system keeps glibc's malloc (also forced for
# sanitizer builds, which replace malloc themselves).
set(XSECT_ALLOCATOR "jemalloc" CACHE STRING "Allocator linked into the executables: jemalloc or system")
set_property(CACHE XSECT_ALLOCATOR PROPERTY STRINGS jemalloc system)
add_library(xsect_allocator INTERFACE)
add_library(xsect::allocator ALIAS xsect_allocator)
if(XSECT_ALLOCATOR STREQUAL "jemalloc" AND NOT XSECT_SANITIZE)
  find_library(XSECT_JEMALLOC_LIBRARY NAMES jemalloc)
  if(XSECT_JEMALLOC_LIBRARY)
    target_link_libraries(xsect_allocator INTERFACE ${XSECT_JEMALLOC_LIBRARY})
    # Its options (decay of freed pages), compiled into each executable.
    target_sources(xsect_allocator INTERFACE ${CMAKE_SOURCE_DIR}/tools/allocator/malloc_conf.c)
    message(STATUS "xsect: allocator jemalloc (${XSECT_JEMALLOC_LIBRARY})")
  else()
    message(WARNING "xsect: libjemalloc not found (apt-get install libjemalloc-dev); "
                    "using the system allocator (slower, same results)")
  endif()
else()
  message(STATUS "xsect: allocator system")
endif()
