// Voxel grids (xsect/meshing/voxel_grid.h): centres, checks, the grid of a box. Plain types.
#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "xsect/common/errors.h"
#include "xsect/meshing/voxel_grid.h"

namespace xsect::meshing {

Point3 VoxelGrid::centre(int i, int j, int k) const {
  const double q[3] = {spacing[0] * i, spacing[1] * j, spacing[2] * k};
  return {origin.x + direction[0][0] * q[0] + direction[0][1] * q[1] + direction[0][2] * q[2],
          origin.y + direction[1][0] * q[0] + direction[1][1] * q[1] + direction[1][2] * q[2],
          origin.z + direction[2][0] * q[0] + direction[2][1] * q[1] + direction[2][2] * q[2]};
}

void check_voxel_grid(const VoxelGrid& g, const std::string& source_name) {
  double total = 1;
  for (int c = 0; c < 3; ++c) {
    if (g.size[c] < 1)
      throw InputError(source_name, std::nullopt, "size",
                       "every axis needs at least one voxel, axis " + std::to_string(c) +
                           " has " + std::to_string(g.size[c]));
    total *= g.size[c];
    if (!(std::isfinite(g.spacing[c]) && g.spacing[c] > 0))
      throw InputError(source_name, std::nullopt, "spacing",
                       "must be finite and > 0 on axis " + std::to_string(c));
  }
  if (total > double(std::numeric_limits<std::int32_t>::max()))
    throw InputError(source_name, std::nullopt, "size",
                     "grid too large (" + std::to_string(total) + " voxels, limit 2^31 - 1)",
                     "use a coarser --spacing");
  for (int c = 0; c < 3; ++c)
    for (int d = c; d < 3; ++d) {
      double s = 0;
      for (int r = 0; r < 3; ++r) s += g.direction[r][c] * g.direction[r][d];
      const double want = c == d ? 1.0 : 0.0;
      if (!(std::abs(s - want) <= 1e-4))
        throw InputError(source_name, std::nullopt, "direction",
                         "direction cosines not orthonormal (columns " + std::to_string(c) +
                             ", " + std::to_string(d) + ": dot " + std::to_string(s) + ")");
    }
}

VoxelGrid box_grid(const Box3& b, double spacing_mm) {
  if (!(std::isfinite(spacing_mm) && spacing_mm > 0))
    throw InputError("", std::nullopt, "--spacing", "must be finite and > 0");
  const double lo[3] = {b.min.x, b.min.y, b.min.z}, hi[3] = {b.max.x, b.max.y, b.max.z};
  VoxelGrid g;
  double o[3];
  for (int c = 0; c < 3; ++c) {
    const double n = std::max(1.0, std::ceil((hi[c] - lo[c]) / spacing_mm));
    if (n > double(std::numeric_limits<std::int32_t>::max()))
      throw InputError("", std::nullopt, "--spacing", "grid too large", "use a coarser spacing");
    g.size[c] = int(n);
    g.spacing[c] = spacing_mm;
    o[c] = 0.5 * (lo[c] + hi[c]) - 0.5 * spacing_mm * (n - 1);
  }
  g.origin = {o[0], o[1], o[2]};
  check_voxel_grid(g, "--spacing");
  return g;
}

}  // namespace xsect::meshing
