// The extended image outside the known region (DESIGN §2 "extended image", §3 step 1).
// See docs/core-fronts.md for the construction and why it is exact.
#include <algorithm>
#include <cmath>

#include "internal/pieces_2d.h"
#include "internal/pieces_exterior.h"
#include "xsect/common/errors.h"

namespace xsect::core::internal {

std::vector<StraightEdge> straight_edges(const std::vector<BoundaryRun>& runs) {
  std::vector<StraightEdge> edges;
  const std::size_t n = runs.size();
  if (n == 0) return edges;
  auto straight_join = [&](std::size_t i) {  // run i-1 and run i continue in one line
    const auto& a = runs[(i + n - 1) % n];
    const auto& b = runs[i];
    return CGAL::orientation(a.from, a.to, b.to) == CGAL::COLLINEAR;
  };
  std::size_t start = n;
  for (std::size_t i = 0; i < n; ++i)
    if (!straight_join(i)) {
      start = i;
      break;
    }
  XSECT_CHECK(start < n, "known-region ring has no corner");
  for (std::size_t k = 0; k < n; ++k) {
    const std::size_t i = (start + k) % n;
    const BoundaryRun& r = runs[i];
    if (k == 0 || !straight_join(i)) {
      edges.push_back({r.from, r.to, {{r.from, r.label}}});
      continue;
    }
    StraightEdge& e = edges.back();
    e.q = r.to;
    if (e.strips.back().label != r.label) e.strips.push_back({r.from, r.label});
  }
  return edges;
}

ExactAffine2 offset_of_edge(const StraightEdge& e) {
  // The length from the lazy differences' doubles, as always (so the rounded λ, part of
  // the exact result, does not change); the form itself on exact values.
  const double len = std::hypot(CGAL::to_double(e.q.x() - e.p.x()), CGAL::to_double(e.q.y() - e.p.y()));
  XSECT_CHECK(len > 0, "zero-length known-region edge");
  const EK::FT lam(1.0 / len);  // normalised once in double, then exact (DESIGN §3)
  const EK::Point_2 &p = CGAL::exact(e.p), &q = CGAL::exact(e.q);
  const EK::FT dx = q.x() - p.x(), dy = q.y() - p.y();
  return {lam * dy, -lam * dx, lam * (dx * p.y() - dy * p.x())};
}

std::vector<LabelledConvex2> cut_into_strips(const Ring2E& face, const StraightEdge& e,
                                             const Affine2& a) {
  std::vector<LabelledConvex2> out;
  if (e.strips.size() == 1) {  // one label along e: the face itself
    if (!face.empty()) out.push_back({face, e.strips[0].label, a});
    return out;
  }
  const EK::Point_2 &p = CGAL::exact(e.p), &q = CGAL::exact(e.q);
  const EK::FT dx = q.x() - p.x(), dy = q.y() - p.y();
  // g_c(x) = d·(x - c): <= 0 before c along the edge direction.
  auto along = [&](const Point2E& pc) {
    const EK::Point_2& c = CGAL::exact(pc);
    return ExactAffine2{dx, dy, -(dx * c.x() + dy * c.y())};
  };
  for (std::size_t k = 0; k < e.strips.size(); ++k) {
    Ring2E r = face;
    if (k > 0) {
      const ExactAffine2 g = along(e.strips[k].from);
      r = clip_convex(r, {-g.a, -g.b, -g.c});
    }
    if (k + 1 < e.strips.size() && !r.empty()) r = clip_convex(r, along(e.strips[k + 1].from));
    if (!r.empty()) out.push_back({std::move(r), e.strips[k].label, a});
  }
  return out;
}

namespace {

bool is_convex_ring(const std::vector<StraightEdge>& edges) {
  const std::size_t m = edges.size();
  if (m < 3) return false;
  for (std::size_t i = 0; i < m; ++i) {
    const auto& e = edges[i];
    const auto& f = edges[(i + 1) % m];
    if (CGAL::orientation(e.p, e.q, f.q) != CGAL::LEFT_TURN) return false;
  }
  return true;
}

}  // namespace

std::vector<LabelledConvex2> extend_image_convex(const std::vector<StraightEdge>& edges,
                                                 const Ring2E& domain,
                                                 std::vector<LabelledConvex2>* faces) {
  const std::size_t m = edges.size();
  std::vector<ExactAffine2> a(m);
  for (std::size_t i = 0; i < m; ++i) a[i] = offset_of_edge(edges[i]);
  std::vector<LabelledConvex2> out;
  for (std::size_t e = 0; e < m; ++e) {
    // Face of e: { a_e >= 0 } ∩ { a_e >= a_j, all j }; neighbours first (they cut most).
    Ring2E r = clip_convex(domain, {-a[e].a, -a[e].b, -a[e].c});
    auto cut = [&](std::size_t j) {
      if (!r.empty()) r = clip_convex(r, {a[j].a - a[e].a, a[j].b - a[e].b, a[j].c - a[e].c});
    };
    cut((e + 1) % m);
    cut((e + m - 1) % m);
    for (std::size_t k = 2; k + 1 < m && !r.empty(); ++k) cut((e + k) % m);
    if (r.empty()) continue;
    const Affine2 ae = a[e].lazy();
    if (faces) faces->push_back({r, 0, ae});
    auto strips = cut_into_strips(r, edges[e], ae);
    out.insert(out.end(), std::make_move_iterator(strips.begin()), std::make_move_iterator(strips.end()));
  }
  return out;
}

std::vector<LabelledConvex2> extend_image(const sections::Section& sec,
                                          const std::vector<KnownPolygonRuns>& boundaries,
                                          const Ring2E& domain,
                                          std::vector<LabelledConvex2>* faces,
                                          bool* convex_max) {
  if (convex_max) *convex_max = false;
  if (boundaries.size() == 1 && boundaries[0].holes.empty()) {
    const auto edges = straight_edges(boundaries[0].outer);
    if (is_convex_ring(edges)) {
      if (convex_max) *convex_max = true;
      return extend_image_convex(edges, domain, faces);
    }
  }
  return extend_image_skeleton(sec, boundaries, domain, faces);
}

}  // namespace xsect::core::internal
