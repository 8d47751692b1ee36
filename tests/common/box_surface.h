#pragma once
// Test helper: the closed, outward-oriented 12-triangle surface of an axis-aligned box.
#include "xsect/meshing/interface_mesh.h"

namespace xsect::test {

inline meshing::LabelSurface box_surface(Point3 lo, Point3 hi, meshing::Label label = 1) {
  meshing::LabelSurface m;
  m.label = label;
  for (int q = 0; q < 8; ++q)
    m.vertices.push_back({(q & 1) ? hi.x : lo.x, (q & 2) ? hi.y : lo.y, (q & 4) ? hi.z : lo.z});
  const int f[6][4] = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4}, {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
  for (const auto& q : f) {
    m.triangles.push_back({q[0], q[1], q[2]});
    m.triangles.push_back({q[0], q[2], q[3]});
  }
  return m;
}

}  // namespace xsect::test
