// xsect::meshing label statistics: area, signed volume, edge-connected components.
#include "xsect/meshing/label_stats.h"

#include <algorithm>
#include <numeric>
#include <unordered_map>

namespace xsect::meshing {

namespace {

struct UnionFind {
  std::vector<std::size_t> parent;
  explicit UnionFind(std::size_t n) : parent(n) { std::iota(parent.begin(), parent.end(), 0); }
  std::size_t find(std::size_t i) {
    while (parent[i] != i) i = parent[i] = parent[parent[i]];
    return i;
  }
  void unite(std::size_t a, std::size_t b) { parent[find(a)] = find(b); }
};

}  // namespace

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

  // Components: triangles sharing an undirected edge (also at non-manifold edges).
  UnionFind uf(s.triangles.size());
  std::unordered_map<std::uint64_t, std::size_t> first_of_edge;
  first_of_edge.reserve(3 * s.triangles.size());
  for (std::size_t i = 0; i < s.triangles.size(); ++i)
    for (int k = 0; k < 3; ++k) {
      auto a = static_cast<std::uint32_t>(s.triangles[i][k]);
      auto b = static_cast<std::uint32_t>(s.triangles[i][(k + 1) % 3]);
      if (a > b) std::swap(a, b);
      const std::uint64_t key = (std::uint64_t(a) << 32) | b;
      auto [it, inserted] = first_of_edge.emplace(key, i);
      if (!inserted) uf.unite(i, it->second);
    }
  for (std::size_t i = 0; i < s.triangles.size(); ++i)
    if (uf.find(i) == i) ++st.components;
  return st;
}

}  // namespace xsect::meshing
