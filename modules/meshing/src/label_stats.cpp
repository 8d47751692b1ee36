// xsect::meshing label statistics: area, signed volume, edge-connected components.
#include "xsect/meshing/label_stats.h"

#include <algorithm>

#include "xsect/meshing/triangle_components.h"

namespace xsect::meshing {

LabelStats label_stats(const LabelSurface& s) {
  LabelStats st;
  st.label = s.label;
  st.triangles = s.triangles.size();
  std::vector<char> used(s.vertices.size(), 0);
  double area = 0, vol6 = 0;
  for (const Tri& t : s.triangles) {
    const Point3& a = s.vertices[t[0]];
    const Point3& b = s.vertices[t[1]];
    const Point3& c = s.vertices[t[2]];
    area += 0.5 * norm(cross(b - a, c - a));
    vol6 += dot(a, cross(b, c));
    for (auto v : t) used[v] = 1;
  }
  st.area_mm2 = area;
  st.volume_mm3 = vol6 / 6.0;
  st.vertices = static_cast<std::size_t>(std::count(used.begin(), used.end(), 1));

  st.components = triangle_components(s.triangles).count;  // edge-connected, also at non-manifold edges
  return st;
}

}  // namespace xsect::meshing
