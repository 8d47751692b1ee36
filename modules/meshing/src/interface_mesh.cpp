#include "xsect/meshing/interface_mesh.h"

#include <algorithm>
#include <set>

namespace xsect::meshing {

LabelSurface extract_label_surface(const InterfaceMesh& m, Label l) {
  LabelSurface s;
  s.label = l;
  std::vector<std::int32_t> remap(m.vertices.size(), -1);
  auto use = [&](std::int32_t v) {
    if (remap[v] < 0) {
      remap[v] = static_cast<std::int32_t>(s.vertices.size());
      s.vertices.push_back(m.vertices[v]);
    }
    return remap[v];
  };
  for (std::size_t t = 0; t < m.triangles.size(); ++t) {
    const Tri& tri = m.triangles[t];
    // Normal points back -> front. For l = back, the normal points out of l: keep.
    if (m.label_back[t] == l && m.label_front[t] != l)
      s.triangles.push_back({use(tri[0]), use(tri[1]), use(tri[2])});
    else if (m.label_front[t] == l && m.label_back[t] != l)
      s.triangles.push_back({use(tri[0]), use(tri[2]), use(tri[1])});
  }
  return s;
}

std::vector<Label> labels_in(const InterfaceMesh& m) {
  std::set<Label> ls;
  for (Label l : m.label_front) if (l != 0) ls.insert(l);
  for (Label l : m.label_back) if (l != 0) ls.insert(l);
  return {ls.begin(), ls.end()};
}

}  // namespace xsect::meshing
