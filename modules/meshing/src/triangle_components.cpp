// xsect::meshing edge-connected triangle components (triangle_components.h).
#include "xsect/meshing/triangle_components.h"

#include <algorithm>
#include <tuple>

#include "xsect/common/union_find.h"

namespace xsect::meshing {

TriangleComponents triangle_components(const std::vector<Tri>& tris,
                                       const std::function<bool(const EdgeTriangles&)>& joins) {
  UnionFind sets(tris.size());  // root: the smallest triangle of its set
  struct Use {
    std::int32_t lo, hi, tri;
  };
  std::vector<Use> uses;
  uses.reserve(3 * tris.size());
  for (std::size_t i = 0; i < tris.size(); ++i)
    for (int k = 0; k < 3; ++k) {
      const std::int32_t a = tris[i][k], b = tris[i][(k + 1) % 3];
      if (a != b) uses.push_back({std::min(a, b), std::max(a, b), static_cast<std::int32_t>(i)});
    }
  std::sort(uses.begin(), uses.end(),
            [](const Use& x, const Use& y) { return std::tie(x.lo, x.hi, x.tri) < std::tie(y.lo, y.hi, y.tri); });
  EdgeTriangles around;
  for (std::size_t b = 0; b < uses.size();) {
    std::size_t e = b + 1;
    while (e < uses.size() && uses[e].lo == uses[b].lo && uses[e].hi == uses[b].hi) ++e;
    around.clear();
    for (std::size_t k = b; k < e; ++k)
      if (around.empty() || around.back() != uses[k].tri) around.push_back(uses[k].tri);
    if (around.size() > 1 && (!joins || joins(around)))
      for (std::size_t k = 1; k < around.size(); ++k) sets.unite(around[0], around[k]);
    b = e;
  }
  TriangleComponents c;
  c.of.resize(tris.size());
  std::vector<std::int32_t> id(tris.size(), -1);  // per root
  for (std::size_t i = 0; i < tris.size(); ++i) {
    const std::int32_t r = sets.find(static_cast<std::int32_t>(i));
    if (id[r] < 0) id[r] = static_cast<std::int32_t>(c.count++);
    c.of[i] = id[r];
  }
  return c;
}

}  // namespace xsect::meshing
