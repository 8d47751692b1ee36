// xsect::fairing nesting guard (internal.h detail::Nesting, docs/fairing.md "Guard"): per
// label, the edge-connected components of its closed surface, grouped so that each group has
// a vertex no other group uses; per group the winding number of the rest of the label's
// surface at that vertex and the exact volume sign of each of its components. Exact: Epick
// predicates on the double coordinates (orientation in 2D and 3D, no construction), volume
// signs by interval arithmetic with an exact rational fallback.
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>

#include <algorithm>

#include "internal.h"
#include "xsect/common/union_find.h"

namespace xsect::fairing::detail {
namespace {

using K = CGAL::Epick;

/// Sign of the yz-orientation of (q, a, b) for q perturbed to q + (0, e, e^2) (simulation of
/// simplicity: the coefficients of 1, e and e^2 in turn; docs/fairing.md "Guard").
int perturbed_orientation(const Point3& q, const Point3& a, const Point3& b) {
  const CGAL::Orientation o = CGAL::orientation(K::Point_2(q.y, q.z), K::Point_2(a.y, a.z), K::Point_2(b.y, b.z));
  if (o != CGAL::COLLINEAR) return o == CGAL::LEFT_TURN ? 1 : -1;
  if (a.z != b.z) return a.z > b.z ? 1 : -1;
  if (b.y != a.y) return b.y > a.y ? 1 : -1;
  return 0;
}

}  // namespace

Nesting::Nesting(const meshing::InterfaceMesh& m) : triangles_(m.triangles) {
  uses_.assign(m.triangles.size(), {});
  for (meshing::Label l : meshing::labels_in(m)) {
    // l's surface and its edge-connected components (as the validator and report.json take them).
    const LabelParts lp = label_parts(m, l);
    const std::vector<std::int32_t>& tris = lp.index;
    const std::vector<meshing::Tri>& local = lp.tris;
    const std::vector<std::int32_t>& comp = lp.parts.of;
    const std::size_t nc = lp.parts.count;
    // (vertex, component) incidences.
    std::vector<std::pair<std::int32_t, std::int32_t>> vc;
    for (std::size_t i = 0; i < local.size(); ++i)
      for (std::int32_t v : local[i]) vc.emplace_back(v, comp[i]);
    std::sort(vc.begin(), vc.end());
    vc.erase(std::unique(vc.begin(), vc.end()), vc.end());
    // Group components until every group has a vertex that no other group uses (the
    // representative: a point on the group, on no other part of l's surface).
    UnionFind gu(nc);
    std::vector<std::int32_t> rep(nc, -1);
    for (bool again = true; again;) {
      again = false;
      std::fill(rep.begin(), rep.end(), -1);
      for (std::size_t i = 0; i < vc.size();) {
        std::size_t j = i;
        bool priv = true;
        const std::int32_t g = gu.find(vc[i].second);
        while (j < vc.size() && vc[j].first == vc[i].first) priv = priv && gu.find(vc[j++].second) == g;
        if (priv && rep[g] < 0) rep[g] = vc[i].first;  // vc is sorted: the smallest such vertex
        i = j;
      }
      for (std::size_t i = 0; i < vc.size();) {
        std::size_t j = i;
        while (j < vc.size() && vc[j].first == vc[i].first) ++j;
        for (std::size_t k = i; k < j; ++k)
          if (rep[gu.find(vc[k].second)] < 0)
            for (std::size_t q = i; q < j; ++q) again = gu.unite(vc[k].second, vc[q].second) || again;
        i = j;
      }
    }
    // Global groups and components of label l.
    std::vector<std::int32_t> gid(nc, -1), cid(nc, -1);
    for (std::size_t c = 0; c < nc; ++c) {
      const std::int32_t r = gu.find(static_cast<std::int32_t>(c));
      if (gid[r] < 0) {
        gid[r] = static_cast<std::int32_t>(groups_.size());
        groups_.push_back({l, rep[r], {}, {}});
      }
    }
    for (std::size_t c = 0; c < nc; ++c) {
      Group& g = groups_[gid[gu.find(static_cast<std::int32_t>(c))]];
      cid[c] = static_cast<std::int32_t>(g.components.size());
      g.components.push_back(static_cast<std::int32_t>(component_count_++));
    }
    for (std::size_t i = 0; i < local.size(); ++i) {
      const std::int32_t g = gid[gu.find(comp[i])];
      uses_[tris[i]].push_back({g, groups_[g].components[cid[comp[i]]],
                                static_cast<std::int8_t>(m.label_back[tris[i]] == l ? 1 : -1)});
    }
    for (const auto& [v, c] : vc) groups_[gid[gu.find(c)]].vertices.push_back(v);
  }
  for (auto& g : groups_) {
    std::sort(g.vertices.begin(), g.vertices.end());
    g.vertices.erase(std::unique(g.vertices.begin(), g.vertices.end()), g.vertices.end());
  }
  for (std::size_t t = 0; t < uses_.size(); ++t)
    for (const Use& u : uses_[t]) terms_.push_back({std::int32_t(t), u.component, u.orientation});
}

Nesting::Signature Nesting::signature(const std::vector<Point3>& p) const {
  Signature sig(groups_.size());
  // Exact volume signs of the components: 6 V = sum of det(a, b, c) over the (oriented)
  // triangles (meshing::volume_signs: intervals, then exact rationals where undecided).
  const std::vector<int> sign = meshing::volume_signs(p, triangles_, terms_, component_count_);
  // Winding numbers: the ray from each group's representative q toward +x (q perturbed to
  // q + (0, e, e^2), so the ray meets no vertex or edge); a crossing of a triangle of the
  // group's label (not of the group) counts +1 where it leaves the label, -1 where it enters.
  std::vector<std::int64_t> winding(groups_.size(), 0);
  std::vector<char> touching(groups_.size(), 0);
  // The pairs (ray, triangle) whose closed boxes meet (the ray's box: [q.x, max(q.x, the
  // triangles' largest x)] × {q.y} × {q.z}): per triangle, the rays with q.y in its y range
  // (the rays sorted by y), then z and x compared. Each pair once, as box_intersection_d
  // gave them (its sorts of all triangle boxes per signature were ~6% of the frog's
  // fairing; perf 2026-12-14); the winding sums and touching flags do not depend on the
  // order of the pairs.
  std::vector<std::pair<double, std::int32_t>> ray_y;  // (q.y, group), sorted
  ray_y.reserve(groups_.size());
  for (std::size_t g = 0; g < groups_.size(); ++g) ray_y.emplace_back(p[groups_[g].rep].y, static_cast<std::int32_t>(g));
  std::sort(ray_y.begin(), ray_y.end());
  auto crossing = [&](std::int32_t g, std::int32_t t) {
    std::int8_t orient = 0;
    for (const Use& u : uses_[t])
      if (groups_[u.group].label == groups_[g].label && u.group != g) orient = u.orientation;
    if (orient == 0) return;
    const Point3& q = p[groups_[g].rep];
    const Point3 &a = p[triangles_[t][0]], &b = p[triangles_[t][1]], &c = p[triangles_[t][2]];
    const int s0 = perturbed_orientation(q, a, b);
    if (s0 == 0 || perturbed_orientation(q, b, c) != s0 || perturbed_orientation(q, c, a) != s0) return;
    // The perturbed q projects inside the triangle, whose normal n = (b - a) x (c - a) has
    // sign(n.x) = s0: the ray meets it iff q lies on the side where (q - a).n has sign -s0.
    const CGAL::Orientation o3 =
        CGAL::orientation(K::Point_3(a.x, a.y, a.z), K::Point_3(b.x, b.y, b.z), K::Point_3(c.x, c.y, c.z),
                          K::Point_3(q.x, q.y, q.z));
    if (o3 == CGAL::COPLANAR) {  // q on the triangle: the guard's intersection test forbids it
      touching[g] = 1;
      return;
    }
    if ((o3 == CGAL::POSITIVE ? 1 : -1) == -s0) winding[g] += s0 * orient;
  };
  for (std::size_t t = 0; t < triangles_.size(); ++t) {
    if (uses_[t].empty()) continue;
    const Point3 &a = p[triangles_[t][0]], &b = p[triangles_[t][1]], &c = p[triangles_[t][2]];
    const double ylo = std::min({a.y, b.y, c.y}), yhi = std::max({a.y, b.y, c.y});
    const double zlo = std::min({a.z, b.z, c.z}), zhi = std::max({a.z, b.z, c.z});
    const double xhi = std::max({a.x, b.x, c.x});  // its x min is below every ray's end
    auto it = std::lower_bound(ray_y.begin(), ray_y.end(), ylo,
                               [](const std::pair<double, std::int32_t>& r, double y) { return r.first < y; });
    for (; it != ray_y.end() && it->first <= yhi; ++it) {
      const Point3& q = p[groups_[std::size_t(it->second)].rep];
      if (zlo <= q.z && q.z <= zhi && q.x <= xhi) crossing(it->second, static_cast<std::int32_t>(t));
    }
  }
  for (std::size_t g = 0; g < groups_.size(); ++g) {
    sig[g].push_back(touching[g] ? kTouching : winding[g]);
    for (std::int32_t c : groups_[g].components) sig[g].push_back(sign[c]);
  }
  return sig;
}

std::vector<std::vector<std::int64_t>> Nesting::canonical(const Signature& s) const {
  std::vector<std::vector<std::int64_t>> out;
  out.reserve(s.size());
  for (std::size_t g = 0; g < s.size(); ++g) {
    std::vector<std::int64_t> key{groups_[g].label, s[g].empty() ? 0 : s[g][0]};
    std::vector<std::int64_t> signs(s[g].begin() + (s[g].empty() ? 0 : 1), s[g].end());
    std::sort(signs.begin(), signs.end());
    key.insert(key.end(), signs.begin(), signs.end());
    out.push_back(std::move(key));
  }
  std::sort(out.begin(), out.end());
  return out;
}

}  // namespace xsect::fairing::detail
