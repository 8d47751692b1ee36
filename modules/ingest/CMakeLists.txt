# xsect::ingest — label images with poses and label volumes -> sections (DESIGN.md §4).
# ITK only here, PRIVATE, and never in a TU with CGAL (LIBRARY-NOTES.md). ITK_USE_FILE is
# included in this directory only: it adds ITK's include dirs and IO factory registration
# directory-wide.
include(${ITK_USE_FILE})
find_package(ZLIB REQUIRED)  # INRIMAGE volumes (.inr.gz), src/inrimage_io.cpp
xsect_add_module(ingest PUBLIC_LIBS xsect::sections
                 PRIVATE_LIBS ${ITK_LIBRARIES} nlohmann_json::nlohmann_json ZLIB::ZLIB)
