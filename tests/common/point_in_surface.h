#pragma once
// Test helper: is a point inside a closed triangle surface? Parity of the crossings of one
// ray in a fixed generic direction (plain doubles; tests call it only at points away from
// the surface, so the ray's rare grazing cases do not matter there).
#include "xsect/meshing/interface_mesh.h"

namespace xsect::test {

inline bool is_inside(const meshing::LabelSurface& s, const Point3& y) {
  const Point3 d{0.5773502691896258, 0.3141592653589793, 0.7539822368615503};
  int hits = 0;
  for (const auto& t : s.triangles) {
    const Point3 a = s.vertices[t[0]], b = s.vertices[t[1]], c = s.vertices[t[2]];
    const Point3 e1 = b - a, e2 = c - a, p = cross(d, e2);
    const double det = dot(e1, p);
    if (det == 0) continue;
    const Point3 tv = y - a;
    const double uu = dot(tv, p) / det;
    if (uu < 0 || uu > 1) continue;
    const Point3 q = cross(tv, e1);
    const double vv = dot(d, q) / det;
    if (vv < 0 || uu + vv > 1) continue;
    if (dot(e2, q) / det > 0) ++hits;
  }
  return hits % 2 == 1;
}

}  // namespace xsect::test
