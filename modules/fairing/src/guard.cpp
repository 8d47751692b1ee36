// Validity guard of the fairing (fair.h): degenerate and improperly intersecting triangles
// among the moved ones. The coordinates are doubles, so the filtered exact predicates of
// Epick decide exactly (no construction is made). Same notion of "improper" as
// eval::validate_interface_mesh: triangles may share a vertex or an edge, nothing else.
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/box_intersection_d.h>
#include <CGAL/intersections.h>

#include "internal.h"

namespace xsect::fairing::detail {
namespace {

using K = CGAL::Epick;
using EP = K::Point_3;

bool same_ray(const EP& v, const EP& a, const EP& c) {
  return CGAL::collinear(v, a, c) && (a - v) * (c - v) > 0;
}

struct Soup {
  std::vector<EP> p;
  const std::vector<meshing::Tri>& t;
  K::Triangle_3 tri(std::size_t i) const { return {p[t[i][0]], p[t[i][1]], p[t[i][2]]}; }
  bool degenerate(std::size_t i) const {
    const auto& c = t[i];
    return c[0] == c[1] || c[1] == c[2] || c[0] == c[2] || CGAL::collinear(p[c[0]], p[c[1]], p[c[2]]);
  }
  bool improper(std::size_t i, std::size_t j) const {
    const auto& ti = t[i];
    const auto& tj = t[j];
    int si[3], sj[3], n = 0;
    for (int a = 0; a < 3; ++a)
      for (int b = 0; b < 3; ++b)
        if (ti[a] == tj[b]) { si[n] = a; sj[n] = b; ++n; }
    if (n == 3) return true;
    if (n == 0) return CGAL::do_intersect(tri(i), tri(j));
    if (n == 2) {
      const EP& u = p[ti[si[0]]];
      const EP& w = p[ti[si[1]]];
      const EP& a = p[ti[3 - si[0] - si[1]]];
      const EP& b = p[tj[3 - sj[0] - sj[1]]];
      return CGAL::coplanar(u, w, a, b) && CGAL::coplanar_orientation(u, w, a, b) == CGAL::POSITIVE;
    }
    const EP& v = p[ti[si[0]]];
    const EP& a = p[ti[(si[0] + 1) % 3]];
    const EP& b = p[ti[(si[0] + 2) % 3]];
    const EP& c = p[tj[(sj[0] + 1) % 3]];
    const EP& d = p[tj[(sj[0] + 2) % 3]];
    if (CGAL::do_intersect(K::Segment_3(a, b), tri(j))) return true;
    if (CGAL::do_intersect(K::Segment_3(c, d), tri(i))) return true;
    return same_ray(v, a, c) || same_ray(v, a, d) || same_ray(v, b, c) || same_ray(v, b, d);
  }
};

}  // namespace

std::vector<std::pair<std::int32_t, std::int32_t>> find_violations(
    const std::vector<Point3>& pts, const std::vector<meshing::Tri>& tris,
    const std::vector<std::int32_t>& candidates) {
  std::vector<std::pair<std::int32_t, std::int32_t>> out;
  if (candidates.empty()) return out;
  Soup s{{}, tris};
  s.p.reserve(pts.size());
  for (const auto& q : pts) s.p.emplace_back(q.x, q.y, q.z);

  using Box = CGAL::Box_intersection_d::Box_with_info_d<double, 3, std::int32_t>;
  auto box_of = [&](std::size_t i) {
    const auto& c = tris[i];
    return Box(s.p[c[0]].bbox() + s.p[c[1]].bbox() + s.p[c[2]].bbox(),
               static_cast<std::int32_t>(i));
  };
  std::vector<char> is_candidate(tris.size(), 0);
  std::vector<Box> moved, all;
  for (std::int32_t i : candidates) {
    if (is_candidate[i]) continue;
    is_candidate[i] = 1;
    if (s.degenerate(i)) out.emplace_back(i, i);
    else moved.push_back(box_of(i));
  }
  if (moved.empty()) return out;
  all.reserve(tris.size());
  for (std::size_t i = 0; i < tris.size(); ++i)
    if (!s.degenerate(i)) all.push_back(box_of(i));
  CGAL::box_intersection_d(moved.begin(), moved.end(), all.begin(), all.end(),
                           [&](const Box& a, const Box& b) {
                             const std::int32_t i = a.info(), j = b.info();
                             if (i == j) return;
                             // a pair of two candidates is seen twice; keep it once
                             if (is_candidate[j] && j < i) return;
                             if (s.improper(i, j)) out.emplace_back(i, j);
                           });
  return out;
}

}  // namespace xsect::fairing::detail
