#pragma once
/// xsect::meshing exact volume signs of closed oriented triangle sets on double vertices.
/// 6 V = sum of det(a, b, c) over the oriented triangles: interval arithmetic first, exact
/// rationals only for the groups whose interval contains 0. Flat loops, no lazy-number
/// expression trees: a million triangles neither blow the stack nor the memory (summing
/// CGAL::Epeck numbers one by one builds a tree as deep as the sum is long, whose recursive
/// destructor overflowed the stack on a 1,018,160-triangle output).
#include <cstddef>
#include <cstdint>
#include <vector>

#include "xsect/meshing/interface_mesh.h"

namespace xsect::meshing {

/// One oriented triangle in one group: `orientation` +1 counts det(a, b, c), -1 its negation.
struct VolumeTerm {
  std::int32_t triangle = 0;
  std::int32_t group = 0;
  std::int8_t orientation = 1;
};

/// Per group (0 .. groups-1), the exact sign (-1, 0, +1) of the sum of its terms'
/// determinants det(p[a], p[b], p[c]) (six times the enclosed volume when the group's
/// triangles form closed surfaces oriented outward).
std::vector<int> volume_signs(const std::vector<Point3>& p, const std::vector<Tri>& triangles,
                              const std::vector<VolumeTerm>& terms, std::size_t groups);

/// The exact sign of det-sum over all `triangles` (one group, every orientation +1).
int volume_sign(const std::vector<Point3>& p, const std::vector<Tri>& triangles);

}  // namespace xsect::meshing
