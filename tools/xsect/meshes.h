#pragma once
// Shared by `xsect slice` and `xsect evaluate`: closed label meshes named on the command line.
#include <cstdint>
#include <string>
#include <vector>

#include "xsect/ingest/slice.h"
#include "xsect/io/mesh_io.h"

namespace xsect::cli {

/// Reads each mesh file (STL/PLY/OBJ/VTP, xsect::io) as one labelled mesh named after its
/// path; label = ids[i], or i + 1 when `ids` is empty. Closedness is checked where the
/// meshes are used (ingest::check_closed_mesh).
inline std::vector<ingest::LabelledMesh> read_labelled_meshes(const std::vector<std::string>& paths,
                                                              const std::vector<std::int32_t>& ids = {}) {
  std::vector<ingest::LabelledMesh> meshes;
  for (std::size_t i = 0; i < paths.size(); ++i) {
    const meshing::LabelSurface s = io::read_label_surface(paths[i]);
    ingest::LabelledMesh m;
    m.label = ids.empty() ? std::int32_t(i + 1) : ids[i];
    m.name = paths[i];
    m.vertices = s.vertices;
    for (const auto& t : s.triangles) m.triangles.push_back({t[0], t[1], t[2]});
    meshes.push_back(std::move(m));
  }
  return meshes;
}

}  // namespace xsect::cli
