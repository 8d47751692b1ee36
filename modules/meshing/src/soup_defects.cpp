// xsect::meshing exact soup defects (soup_defects.h). Intersections are tested on the
// triangle soup (box_intersection_d, or a uniform grid for the guard's candidates, for candidate
// pairs; exact predicates for each pair), not
// through Polygon_mesh_processing: label surfaces and the interface mesh may be non-manifold
// at edges and vertices, which a halfedge mesh cannot hold.
#include "xsect/meshing/parallel.h"
#include "xsect/meshing/soup_defects.h"

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/box_intersection_d.h>
#include <CGAL/intersections.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <optional>
#include <tuple>
#include <type_traits>
#include <unordered_map>

namespace xsect::meshing {

namespace {

/// A triangle soup with exact points. With `weld`, vertices with equal coordinates share one
/// id (the validator's view of a soup); without, ids are the input indices (the fairing
/// guard's view: two vertices that happen to coincide are still two vertices).
template <class K>
struct ExactSoup {
  using EP = typename K::Point_3;
  std::vector<EP> points;
  std::vector<std::array<std::size_t, 3>> tris;
  std::vector<char> degenerate;

  /// `only` (optional, per triangle): the triangles that will be tested; the others are
  /// never looked at, so their degeneracy is not evaluated (left 0).
  ExactSoup(const std::vector<Point3>& v, const std::vector<Tri>& t, bool weld, const std::vector<char>* only = nullptr) {
    std::vector<std::size_t> canon(v.size());
    if (weld) {
      std::vector<std::size_t> first;
      canon = equal_coordinate_ids(v, &first);
      points.reserve(first.size());
      for (std::size_t i : first) points.emplace_back(v[i].x, v[i].y, v[i].z);
    } else {
      points.reserve(v.size());
      for (std::size_t i = 0; i < v.size(); ++i) {
        points.emplace_back(v[i].x, v[i].y, v[i].z);
        canon[i] = i;
      }
    }
    tris.reserve(t.size());
    degenerate.resize(t.size(), 0);
    for (std::size_t i = 0; i < t.size(); ++i) {
      tris.push_back({canon[std::size_t(t[i][0])], canon[std::size_t(t[i][1])], canon[std::size_t(t[i][2])]});
      if (only && !(*only)[i]) continue;
      const auto& c = tris.back();
      degenerate[i] = c[0] == c[1] || c[1] == c[2] || c[0] == c[2] ||
                      CGAL::collinear(points[c[0]], points[c[1]], points[c[2]]);
    }
  }
  /// Degeneracy of triangle i from its current points (ids by index: no welding).
  bool is_degenerate(std::size_t i) const {
    const auto& c = tris[i];
    return c[0] == c[1] || c[1] == c[2] || c[0] == c[2] ||
           CGAL::collinear(points[c[0]], points[c[1]], points[c[2]]);
  }
  typename K::Triangle_3 triangle(std::size_t i) const {
    return {points[tris[i][0]], points[tris[i][1]], points[tris[i][2]]};
  }
  CGAL::Bbox_3 bbox(std::size_t i) const {
    return points[tris[i][0]].bbox() + points[tris[i][1]].bbox() + points[tris[i][2]].bbox();
  }
};

/// True when the ray from v through a and the ray from v through c overlap beyond v.
template <class EP>
bool same_ray(const EP& v, const EP& a, const EP& c) {
  return CGAL::collinear(v, a, c) && (a - v) * (c - v) > 0;
}

/// The projection of p that drops coordinate `axis`.
template <class K>
typename K::Point_2 drop(const typename K::Point_3& p, int axis) {
  return axis == 0 ? typename K::Point_2(p.y(), p.z())
                   : axis == 1 ? typename K::Point_2(p.z(), p.x()) : typename K::Point_2(p.x(), p.y());
}

/// A coordinate axis along which both triangles (p0 p1 p2) and (q0 q1 q2) project to
/// non-degenerate triangles, with the orientations of the projections; axis -1 if none.
template <class K>
struct Projection {
  int axis = -1;
  CGAL::Orientation op = CGAL::COLLINEAR, oq = CGAL::COLLINEAR;
};
template <class K, class EP = typename K::Point_3>
Projection<K> common_projection(const EP& p0, const EP& p1, const EP& p2, const EP& q0, const EP& q1,
                                const EP& q2) {
  Projection<K> r;
  for (int axis = 2; axis >= 0; --axis) {
    const auto op = CGAL::orientation(drop<K>(p0, axis), drop<K>(p1, axis), drop<K>(p2, axis));
    if (op == CGAL::COLLINEAR) continue;
    const auto oq = CGAL::orientation(drop<K>(q0, axis), drop<K>(q1, axis), drop<K>(q2, axis));
    if (oq == CGAL::COLLINEAR) continue;
    r.axis = axis;
    r.op = op;
    r.oq = oq;
    return r;
  }
  return r;
}

/// Do non-degenerate triangles i and j meet other than in their shared vertices / edge?
/// Before the 3D tests, exact 2D tests on a projection along a coordinate axis prove the
/// common cases disjoint (neighbours in a planar patch: coplanar, so the 3D orientation
/// tests are exactly zero and CGAL's filters fall back to multiprecision). A projection
/// only ever proves "disjoint"; anything it cannot prove goes to the 3D test.
/// Sign of orient3d(a, b, c, d) when a floating-point evaluation certifies it, else 0:
/// Shewchuk's first-stage filter (orient3dfast with its error bound o3derrboundA = (7 + 56 eps)
/// eps times the permanent, eps = 2^-53), which covers the rounding of the differences too.
/// A filter, not a tolerance: 0 leaves the decision to the exact predicates. (CGAL's own
/// filtered Orientation_3 falls back to exact arithmetic where the sign is 0, which is
/// common here: triangles of one planar patch; so it is not used as this first test.)
template <class P>
int certified_orientation(const P& a, const P& b, const P& c, const P& d) {
  const double adx = a.x() - d.x(), bdx = b.x() - d.x(), cdx = c.x() - d.x();
  const double ady = a.y() - d.y(), bdy = b.y() - d.y(), cdy = c.y() - d.y();
  const double adz = a.z() - d.z(), bdz = b.z() - d.z(), cdz = c.z() - d.z();
  const double bdxcdy = bdx * cdy, cdxbdy = cdx * bdy, cdxady = cdx * ady, adxcdy = adx * cdy,
               adxbdy = adx * bdy, bdxady = bdx * ady;
  const double det = adz * (bdxcdy - cdxbdy) + bdz * (cdxady - adxcdy) + cdz * (adxbdy - bdxady);
  const double permanent = (std::abs(bdxcdy) + std::abs(cdxbdy)) * std::abs(adz) +
                           (std::abs(cdxady) + std::abs(adxcdy)) * std::abs(bdz) +
                           (std::abs(adxbdy) + std::abs(bdxady)) * std::abs(cdz);
  constexpr double eps = 1.1102230246251565e-16;  // 2^-53
  constexpr double bound = (7.0 + 56.0 * eps) * eps;
  // (Below ~1e-280 the products may be subnormal and the bound no longer holds: no verdict.)
  if (!(permanent > 1e-280) || !std::isfinite(permanent)) return 0;
  const double err = bound * permanent;
  if (det > err) return 1;
  if (-det > err) return -1;
  return 0;
}

/// Devillers and Guigue's decision (2002) for triangles (p0 p1 p2) and (q0 q1 q2) that each
/// cross the other's plane, on certified signs: 1 they meet, 0 they do not, -1 no verdict (a
/// sign not certified). sp[k]: the side of p_k of q's plane, sq[k]: of q_k of p's plane, as
/// CGAL's orientation (the sign of det[b - a, c - a, d - a], the negated orient3d of
/// certified_orientation); all nonzero, neither all equal. Checked against
/// CGAL::do_intersect on 1.2M random crossing pairs (half on a small integer grid: touching
/// and coplanar-edge cases), no disagreement.
template <class EP>
int crossing_triangles(const EP& p0, const EP& p1, const EP& p2, const EP& q0, const EP& q1, const EP& q2,
                       const int* sp, const int* sq) {
  const auto o = [](const EP& a, const EP& b, const EP& c, const EP& d) { return -certified_orientation(a, b, c, d); };
  const auto alone = [](const int* x) {  // the index of the sign unlike the other two
    return x[0] != x[1] && x[0] != x[2] ? 0 : x[1] != x[0] && x[1] != x[2] ? 1 : 2;
  };
  const EP* p[3] = {&p0, &p1, &p2};
  const EP* q[3] = {&q0, &q1, &q2};
  // p rotated so that P0 is alone on its side of q's plane (a rotation keeps p's plane, so
  // sq); that side negative: q1 and q2 swapped, which turns q's plane (P0 then positive).
  const int a = alone(sp);
  const EP* P0 = p[a];
  const EP* P1 = p[(a + 1) % 3];
  const EP* P2 = p[(a + 2) % 3];
  const EP* Q[3] = {q[0], q[1], q[2]};
  int s[3] = {sq[0], sq[1], sq[2]};
  if (sp[a] < 0) {
    std::swap(Q[1], Q[2]);
    std::swap(s[1], s[2]);
  }
  // q rotated so that R0 is alone on its side of p's plane; that side negative: P1 and P2
  // swapped (p's plane turned; P0 stays on the positive side of q's).
  const int b = alone(s);
  const EP* R0 = Q[b];
  const EP* R1 = Q[(b + 1) % 3];
  const EP* R2 = Q[(b + 2) % 3];
  if (s[b] < 0) std::swap(P1, P2);
  // They meet iff o(P0, P1, R0, R1) <= 0 and o(P0, P2, R2, R0) <= 0.
  const int t1 = o(*P0, *P1, *R0, *R1);
  if (t1 > 0) return 0;
  const int t2 = o(*P0, *P2, *R2, *R0);
  if (t2 > 0) return 0;
  return t1 < 0 && t2 < 0 ? 1 : -1;
}

template <class K>
bool improper_intersection(const ExactSoup<K>& s, std::size_t i, std::size_t j) {
  using EP = typename K::Point_3;
  const auto& ti = s.tris[i];
  const auto& tj = s.tris[j];
  int shared_i[3], shared_j[3], n = 0;
  for (int a = 0; a < 3; ++a)
    for (int b = 0; b < 3; ++b)
      if (ti[a] == tj[b]) { shared_i[n] = a; shared_j[n] = b; ++n; }
  const auto& P = s.points;
  if (n == 3) return true;  // the same triangle twice
  if (n == 0) {
    // One triangle strictly on one side of the other's plane (certified in doubles; no
    // verdict falls through): disjoint. Stacked near-parallel triangles (a dense sweep of
    // frames, docs/fairing.md) are rejected here before the projection tests.
    // sq: tj's corners against i's plane, sp: ti's against j's (CGAL's sign convention; 0:
    // not certified).
    int sq[3], sp[3];
    for (int k = 0; k < 3; ++k) sq[k] = -certified_orientation(P[ti[0]], P[ti[1]], P[ti[2]], P[tj[k]]);
    if (sq[0] != 0 && sq[0] == sq[1] && sq[1] == sq[2]) return false;
    for (int k = 0; k < 3; ++k) sp[k] = -certified_orientation(P[tj[0]], P[tj[1]], P[tj[2]], P[ti[k]]);
    if (sp[0] != 0 && sp[0] == sp[1] && sp[1] == sp[2]) return false;
    // Each crosses the other's plane, every sign certified: decided by the signs of two more
    // orientations (1,476,377 of the frog's 5.7M pairs without a shared vertex went on to
    // CGAL's 3D test, after the projection's 2D test, before session 12).
    if (sq[0] * sq[1] * sq[2] != 0 && sp[0] * sp[1] * sp[2] != 0) {
      const int c = crossing_triangles(P[ti[0]], P[ti[1]], P[ti[2]], P[tj[0]], P[tj[1]], P[tj[2]], sp, sq);
      if (c >= 0) return c == 1;
    }
    // Disjoint projections (any axis) mean disjoint triangles.
    const auto pr = common_projection<K>(P[ti[0]], P[ti[1]], P[ti[2]], P[tj[0]], P[tj[1]], P[tj[2]]);
    if (pr.axis >= 0) {
      const int ax = pr.axis;
      const typename K::Triangle_2 a(drop<K>(P[ti[0]], ax), drop<K>(P[ti[1]], ax), drop<K>(P[ti[2]], ax));
      const typename K::Triangle_2 b(drop<K>(P[tj[0]], ax), drop<K>(P[tj[1]], ax), drop<K>(P[tj[2]], ax));
      if (!CGAL::do_intersect(a, b)) return false;
    }
    return CGAL::do_intersect(s.triangle(i), s.triangle(j));
  }
  if (n == 2) {
    // Non-coplanar triangles through a common edge meet only in it; coplanar ones overlap
    // iff their third vertices lie on the same side of the edge. A projection in which
    // (u, w, a) is non-degenerate maps a common plane affinely onto the coordinate plane,
    // so third vertices strictly on opposite sides there are on opposite sides in it (and
    // non-coplanar triangles do not overlap anyway).
    const EP& u = P[ti[shared_i[0]]];
    const EP& w = P[ti[shared_i[1]]];
    const EP& a = P[ti[3 - shared_i[0] - shared_i[1]]];
    const EP& b = P[tj[3 - shared_j[0] - shared_j[1]]];
    // Certified non-coplanar (the double filter proves it; no verdict falls through): they
    // meet in the edge only. Most pairs of a curved surface; 196k of the 1.1M pairs of a
    // full guard round on the frog (every 8th slice).
    if (certified_orientation(u, w, a, b) != 0) return false;
    const auto pr = common_projection<K>(u, w, a, u, w, b);
    if (pr.axis >= 0 && pr.op != pr.oq) return false;
    return CGAL::coplanar(u, w, a, b) && CGAL::coplanar_orientation(u, w, a, b) == CGAL::POSITIVE;
  }
  // One shared vertex v: T1 = (v, a, b), T2 = (v, c, d) meet beyond v iff an opposite edge
  // meets the other triangle, or an edge of T1 at v runs along an edge of T2 at v.
  const EP& v = P[ti[shared_i[0]]];
  const EP& a = P[ti[(shared_i[0] + 1) % 3]];
  const EP& b = P[ti[(shared_i[0] + 2) % 3]];
  const EP& c = P[tj[(shared_j[0] + 1) % 3]];
  const EP& d = P[tj[(shared_j[0] + 2) % 3]];
  // One triangle's far vertices certified strictly on one side of the other's plane: the
  // one lies in an open half-space but for v, so they meet in v only (no edge along another
  // either). 710k of the 1.1M pairs of a full guard round on the frog share one vertex.
  const auto off_plane = [](const EP& p0, const EP& p1, const EP& p2, const EP& q0, const EP& q1) {
    const int s0 = certified_orientation(p0, p1, p2, q0);
    return s0 != 0 && certified_orientation(p0, p1, p2, q1) == s0;
  };
  if (off_plane(v, a, b, c, d) || off_plane(v, c, d, a, b)) return false;
  {
    // A projection in which both triangles are non-degenerate maps no point of either
    // other than v onto v's image (that would need a segment along the axis in it), so if
    // the two projected triangles lie in closed half-planes of a line through v's image
    // that holds no point of either other than it, the triangles meet only in v. Tried on
    // the lines along the four edges at v: (v, e) separates when the other triangle's two
    // far vertices are strictly on the side away from the triangle of e.
    const auto pr = common_projection<K>(v, a, b, v, c, d);
    if (pr.axis >= 0) {
      const int ax = pr.axis;
      const auto V = drop<K>(v, ax), A = drop<K>(a, ax), B = drop<K>(b, ax), C = drop<K>(c, ax),
                 D = drop<K>(d, ax);
      // (v, a): b is on side op; (v, b): a is on side -op. Likewise for T2 with oq.
      const auto op = pr.op, oq = pr.oq;
      const auto away = [](CGAL::Orientation o) { return o == CGAL::LEFT_TURN ? CGAL::RIGHT_TURN : CGAL::LEFT_TURN; };
      if ((CGAL::orientation(V, A, C) == away(op) && CGAL::orientation(V, A, D) == away(op)) ||
          (CGAL::orientation(V, B, C) == op && CGAL::orientation(V, B, D) == op) ||
          (CGAL::orientation(V, C, A) == away(oq) && CGAL::orientation(V, C, B) == away(oq)) ||
          (CGAL::orientation(V, D, A) == oq && CGAL::orientation(V, D, B) == oq))
        return false;
    }
  }
  if (CGAL::do_intersect(typename K::Segment_3(a, b), s.triangle(j))) return true;
  if (CGAL::do_intersect(typename K::Segment_3(c, d), s.triangle(i))) return true;
  return same_ray(v, a, c) || same_ray(v, a, d) || same_ray(v, b, c) || same_ray(v, b, d);
}

}  // namespace

std::vector<std::size_t> equal_coordinate_ids(const std::vector<Point3>& v, std::vector<std::size_t>* first) {
  const std::size_t n = v.size();
  auto less = [&](std::size_t a, std::size_t b) {
    return std::tie(v[a].x, v[a].y, v[a].z) < std::tie(v[b].x, v[b].y, v[b].z);
  };
  std::vector<std::size_t> order(n);
  for (std::size_t i = 0; i < n; ++i) order[i] = i;
  // By coordinates, then by index: each run of equal coordinates starts with its first vertex.
  std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return less(a, b) || (!less(b, a) && a < b); });
  std::vector<std::size_t> head(n);  // vertex -> first vertex with its coordinates
  for (std::size_t k = 0; k < n; ++k)
    head[order[k]] = k > 0 && !less(order[k - 1], order[k]) ? head[order[k - 1]] : order[k];
  std::vector<std::size_t> ids(n);
  if (first) first->clear();
  std::size_t next = 0;
  for (std::size_t i = 0; i < n; ++i) {
    if (head[i] == i) {
      ids[i] = next++;
      if (first) first->push_back(i);
    } else {
      ids[i] = ids[head[i]];  // head[i] < i: already numbered
    }
  }
  return ids;
}

SoupDefects find_soup_defects(const std::vector<Point3>& v, const std::vector<Tri>& t, const ParallelLoop& parallel) {
  // Epick, as in find_soup_defects_of: only predicates on the double coordinates (exact,
  // filtered), so the answer is Epeck's without building lazy points and triangles (this
  // runs on every full mesh the rounding repair and the validator check).
  const ExactSoup<CGAL::Epick> s(v, t, /*weld=*/true);
  SoupDefects out;
  out.degenerate = s.degenerate;
  using Box = CGAL::Box_intersection_d::Box_with_info_d<double, 3, std::size_t>;
  std::vector<Box> boxes;
  boxes.reserve(s.tris.size());
  for (std::size_t i = 0; i < s.tris.size(); ++i) {
    if (s.degenerate[i]) continue;
    boxes.emplace_back(s.bbox(i), i);
  }
  if (!parallel || s.tris.size() > std::numeric_limits<std::uint32_t>::max()) {
    CGAL::box_self_intersection_d(boxes.begin(), boxes.end(), [&](const Box& x, const Box& y) {
      const std::size_t i = std::min(x.info(), y.info()), j = std::max(x.info(), y.info());
      if (improper_intersection(s, i, j)) out.intersecting.emplace_back(i, j);
    });
  } else {
    // The box search is split too (it was ~15% of the conform stage at 100 sections, serial
    // on one core): the boxes in order of (xmin, index) are cut into slabs of consecutive
    // ranks; slab s searches its own boxes among themselves and against the boxes of earlier
    // slabs that reach its smallest xmin (`lo`). A pair of intersecting closed boxes is
    // found exactly once, in the slab of the box that comes later in that order: the
    // earlier one starts no later and ends at or after the later one's xmin >= lo. The
    // exact tests run inside the slab's search. The pairs are sorted, so the result does
    // not depend on the slabs or on the threads.
    const std::size_t nb = boxes.size();
    std::vector<std::uint32_t> order(nb);
    for (std::size_t k = 0; k < nb; ++k) order[k] = std::uint32_t(k);
    std::sort(order.begin(), order.end(), [&](std::uint32_t a, std::uint32_t b) {
      const double xa = boxes[a].min_coord(0), xb = boxes[b].min_coord(0);
      return xa < xb || (xa == xb && a < b);
    });
    const std::size_t slabs = nb == 0 ? 0 : std::clamp<std::size_t>(nb / 1024, 1, 64);
    auto slab_begin = [&](std::size_t sl) { return sl * nb / slabs; };
    std::vector<double> lo(slabs);
    for (std::size_t sl = 0; sl < slabs; ++sl) lo[sl] = boxes[order[slab_begin(sl)]].min_coord(0);
    // Copies keep the boxes' ids (CGAL's ID_EXPLICIT numbers, given at construction above).
    std::vector<std::vector<Box>> own(slabs), reach(slabs);
    for (std::size_t sl = 0; sl < slabs; ++sl) {
      own[sl].reserve(slab_begin(sl + 1) - slab_begin(sl));
      for (std::size_t k = slab_begin(sl); k < slab_begin(sl + 1); ++k) {
        const Box& b = boxes[order[k]];
        own[sl].push_back(b);
        for (std::size_t m = sl + 1; m < slabs && lo[m] <= b.max_coord(0); ++m) reach[m].push_back(b);
      }
    }
    std::vector<std::vector<std::pair<std::size_t, std::size_t>>> found(slabs);
    parallel(slabs, [&](std::size_t sl) {
      auto test = [&](const Box& x, const Box& y) {
        const std::size_t i = std::min(x.info(), y.info()), j = std::max(x.info(), y.info());
        if (improper_intersection(s, i, j)) found[sl].emplace_back(i, j);
      };
      CGAL::box_self_intersection_d(own[sl].begin(), own[sl].end(), test);
      if (!reach[sl].empty()) CGAL::box_intersection_d(own[sl].begin(), own[sl].end(), reach[sl].begin(), reach[sl].end(), test);
    });
    std::size_t total = 0;
    for (const auto& f : found) total += f.size();
    out.intersecting.reserve(total);
    for (const auto& f : found) out.intersecting.insert(out.intersecting.end(), f.begin(), f.end());
  }
  std::sort(out.intersecting.begin(), out.intersecting.end());
  return out;
}

namespace {

/// [lo, hi] containing the exact p·e of the doubles p and e, from the rounded dot product: its
/// error is below 3u Σ|p_i e_i| (u = 2^-53) plus 3 half-subnormals for products that
/// underflow, the rounding of h ± err below u (Σ|p_i e_i| + err); 8u Σ|p_i e_i| + 8 subnormals
/// covers all of it with room. Non-finite: unbounded. A bound, not a tolerance: it only
/// widens the interval, so no pair that meets is dropped.
std::pair<double, double> projection_interval(const Point3& p, const Vector3& e) {
  const double h = p.x * e.x + p.y * e.y + p.z * e.z;
  const double mag = std::abs(p.x * e.x) + std::abs(p.y * e.y) + std::abs(p.z * e.z);
  constexpr double inf = std::numeric_limits<double>::infinity();
  if (!std::isfinite(h) || !std::isfinite(mag)) return {-inf, inf};
  const double err = 8 * 1.1102230246251565e-16 * mag + 4.9406564584124654e-324 * 8;
  return {h - err, h + err};
}

/// Per triangle: 1 if its box may meet a candidate's box (every candidate is such a
/// triangle). With few candidates (the guards' later rounds: a few halved vertices), a coarse
/// grid over the vertices' box marks the cells the candidates' boxes cover, and a triangle
/// is near when its box reaches a marked cell (a 3D prefix count of the marks answers "any
/// marked cell in this range" at once). The cell of a coordinate is monotone in it, so two
/// boxes that share a point share that point's cell: no pair is lost. With many candidates
/// (or non-finite coordinates) every triangle is near. Measured 2026-12-14: 163 of the 185
/// calls of the frog's 17-slice fairing had < 15% of the triangles as candidates, each
/// sorting the boxes of all 124k triangles.
std::vector<char> triangles_near_candidates(const std::vector<Point3>& v, const std::vector<Tri>& t,
                                            const std::vector<std::int32_t>& candidates,
                                            const std::vector<char>& is_candidate) {
  if (candidates.size() * 4 >= t.size()) return std::vector<char>(t.size(), 1);
  constexpr double inf = std::numeric_limits<double>::infinity();
  double lo[3] = {inf, inf, inf}, hi[3] = {-inf, -inf, -inf};
  for (const Point3& p : v) {
    const double c[3] = {p.x, p.y, p.z};
    for (int k = 0; k < 3; ++k) lo[k] = std::min(lo[k], c[k]), hi[k] = std::max(hi[k], c[k]);
  }
  for (int k = 0; k < 3; ++k)
    if (!std::isfinite(lo[k]) || !std::isfinite(hi[k])) return std::vector<char>(t.size(), 1);
  constexpr int n = 32;  // cells per axis
  double scale[3];
  for (int k = 0; k < 3; ++k) scale[k] = hi[k] > lo[k] ? n / (hi[k] - lo[k]) : 0;
  auto cell = [&](double x, int k) { return std::clamp(int(std::floor((x - lo[k]) * scale[k])), 0, n - 1); };
  auto range = [&](const Tri& q, int r[6]) {  // cells of q's box: low corner r[0..2], high r[3..5]
    for (int k = 0; k < 3; ++k) {
      double a = inf, b = -inf;
      for (std::int32_t c : q) {
        const Point3& p = v[std::size_t(c)];
        const double x = k == 0 ? p.x : k == 1 ? p.y : p.z;
        a = std::min(a, x), b = std::max(b, x);
      }
      r[k] = cell(a, k), r[k + 3] = cell(b, k);
    }
  };
  // Marks at (i + 1, j + 1, k + 1), then their prefix count (a zero border at index 0).
  const int m = n + 1;
  std::vector<std::int32_t> count(std::size_t(m) * m * m, 0);
  auto at = [&](int i, int j, int k) -> std::int32_t& { return count[(std::size_t(i) * m + j) * m + k]; };
  for (std::int32_t i : candidates) {
    int r[6];
    range(t[std::size_t(i)], r);
    for (int a = r[0]; a <= r[3]; ++a)
      for (int b = r[1]; b <= r[4]; ++b)
        for (int c = r[2]; c <= r[5]; ++c) at(a + 1, b + 1, c + 1) = 1;
  }
  for (int a = 1; a < m; ++a)
    for (int b = 1; b < m; ++b)
      for (int c = 1; c < m; ++c)
        at(a, b, c) += at(a - 1, b, c) + at(a, b - 1, c) + at(a, b, c - 1) - at(a - 1, b - 1, c) -
                       at(a - 1, b, c - 1) - at(a, b - 1, c - 1) + at(a - 1, b - 1, c - 1);
  std::vector<char> near = is_candidate;
  for (std::size_t i = 0; i < t.size(); ++i) {
    if (near[i]) continue;
    int r[6];
    range(t[i], r);
    const int a0 = r[0], b0 = r[1], c0 = r[2], a1 = r[3] + 1, b1 = r[4] + 1, c1 = r[5] + 1;
    near[i] = at(a1, b1, c1) - at(a0, b1, c1) - at(a1, b0, c1) - at(a1, b1, c0) + at(a0, b0, c1) + at(a0, b1, c0) +
                      at(a1, b0, c0) - at(a0, b0, c0) >
              0;
  }
  return near;
}


using Box6 = std::array<double, 6>;  ///< lo x y z, hi x y z

Box6 box_of(const std::vector<Point3>& v, const Tri& q) {
  const Point3 &a = v[std::size_t(q[0])], &b = v[std::size_t(q[1])], &c = v[std::size_t(q[2])];
  return {std::min({a.x, b.x, c.x}), std::min({a.y, b.y, c.y}), std::min({a.z, b.z, c.z}),
          std::max({a.x, b.x, c.x}), std::max({a.y, b.y, c.y}), std::max({a.z, b.z, c.z})};
}

bool boxes_meet(const Box6& a, const Box6& c) {  // closed boxes, as box_intersection_d's default
  return !(a[0] > c[3] || c[0] > a[3] || a[1] > c[4] || c[1] > a[4] || a[2] > c[5] || c[2] > a[5]);
}

/// The guard's uniform grid: cell of coordinate x along axis k = floor((x - lo_k) / h),
/// clamped to [0, 2^21 - 1] — monotone in x, so two boxes that share a point share that
/// point's cell, and the cell of the lowest corner of two meeting boxes' intersection (the
/// componentwise max of their low corners) lies in the cell ranges of both: a pair is taken
/// in that one cell only, so never twice. Vertices may leave the box the grid was made for
/// (the clamped cells still hold them). Cell size and origin decide the cost, never the pairs.
struct CellGrid {
  static constexpr std::int64_t kMax = (std::int64_t(1) << 21) - 1;
  double lo[3] = {0, 0, 0};
  double h = 1;
  std::int64_t cell(double x, int k) const {
    return std::int64_t(std::clamp(std::floor((x - lo[k]) / h), 0.0, double(kMax)));
  }
  std::array<std::int32_t, 6> range(const Box6& b) const {
    std::array<std::int32_t, 6> r;
    for (int k = 0; k < 3; ++k) r[k] = std::int32_t(cell(b[k], k)), r[k + 3] = std::int32_t(cell(b[k + 3], k));
    return r;
  }
  static std::uint64_t key(std::int64_t i, std::int64_t j, std::int64_t k) {
    return (std::uint64_t(i) << 42) | (std::uint64_t(j) << 21) | std::uint64_t(k);
  }
  /// The key of the cell where boxes a and c (which meet) are paired, the cell of the
  /// componentwise max of their low corners, from the low-corner cells a[0..2], c[0..2] (as
  /// in range()): cell() is non-decreasing in x, so cell(max(x, y)) = max(cell(x), cell(y))
  /// exactly (no division or floor per pair).
  template <class A, class C>
  static std::uint64_t pair_key_of_cells(const A& a, const C& c) {
    return key(std::max(a[0], c[0]), std::max(a[1], c[1]), std::max(a[2], c[2]));
  }
  static double cells_of(const std::array<std::int32_t, 6>& r) {  // a double: may exceed 2^63
    return double(r[3] - r[0] + 1) * double(r[4] - r[1] + 1) * double(r[5] - r[2] + 1);
  }
  template <class F>
  static void for_each_cell(const std::array<std::int32_t, 6>& r, F&& f) {
    for (std::int64_t i = r[0]; i <= r[3]; ++i)
      for (std::int64_t j = r[1]; j <= r[4]; ++j)
        for (std::int64_t k = r[2]; k <= r[5]; ++k) f(key(i, j, k));
  }
};

/// A grid for `boxes`: h = the median of their largest extents, doubled until they cover at
/// most 16 cells each on average (a few huge boxes, a wide spread of sizes). Nothing when a
/// coordinate is not finite or the entries would exceed 2^31 (the caller uses
/// box_intersection_d then). `total`: the entries.
std::optional<CellGrid> choose_grid(const std::vector<Box6>& boxes, std::size_t& total) {
  const std::size_t n = boxes.size();
  CellGrid g;
  double hi[3];
  for (int k = 0; k < 3; ++k) g.lo[k] = std::numeric_limits<double>::infinity(), hi[k] = -g.lo[k];
  std::vector<double> extent(n);
  for (std::size_t a = 0; a < n; ++a) {
    const Box6& b = boxes[a];
    for (int k = 0; k < 3; ++k) {
      if (!std::isfinite(b[k]) || !std::isfinite(b[k + 3])) return std::nullopt;
      g.lo[k] = std::min(g.lo[k], b[k]);
      hi[k] = std::max(hi[k], b[k + 3]);
    }
    extent[a] = std::max({b[3] - b[0], b[4] - b[1], b[5] - b[2]});
  }
  if (n == 0) {
    for (int k = 0; k < 3; ++k) g.lo[k] = 0;
    total = 0;
    return g;
  }
  std::nth_element(extent.begin(), extent.begin() + std::ptrdiff_t(n / 2), extent.end());
  const double span = std::max({hi[0] - g.lo[0], hi[1] - g.lo[1], hi[2] - g.lo[2]});
  g.h = extent[n / 2];
  if (!(g.h > 0)) g.h = span > 0 ? span / 64 : 1;
  g.h = std::max(g.h, span / double(CellGrid::kMax - 2));
  if (!std::isfinite(g.h) || !(g.h > 0)) return std::nullopt;
  double sum = 0;
  for (int attempt = 0; attempt < 64; ++attempt) {
    sum = 0;
    for (const Box6& b : boxes) sum += CellGrid::cells_of(g.range(b));
    if (sum <= 16.0 * double(n)) break;
    g.h *= 2;
  }
  if (!(sum < 2147483648.0)) return std::nullopt;  // 32-bit entry offsets
  total = std::size_t(sum);
  return g;
}

/// One triangle in one cell, with a copy of its box (the pair loops read entries in sequence:
/// reading boxes and filter extents through the triangle index was most of their time).
struct Entry {
  Box6 box;
  std::pair<double, double> along;  ///< extent along the filter direction (unbounded without one)
  std::uint64_t key;
  std::int32_t tri;
  std::int32_t candidate;
  std::array<std::int32_t, 3> low;  ///< the cells of the box's low corner (CellGrid::range)
};

/// Entries bucketed by a hash of their cell (one counting sort): a bucket holds every entry
/// of its cells (and, rarely, of other cells: compare keys).
struct Buckets {
  int bits = 0;
  std::vector<std::uint32_t> start;
  std::vector<Entry> e;
  std::vector<std::array<std::int32_t, 6>> ranges;  ///< build's scratch: the cells of each box
  std::size_t of(std::uint64_t key) const { return std::size_t((key * 0x9E3779B97F4A7C15ull) >> (64 - bits)); }
  /// No bucket (buckets() == 0); the vectors keep their capacity for the next build, and `e`
  /// its old entries, which no bucket reaches (build overwrites every entry it places).
  void reset() {
    bits = 0;
    start.clear();
  }
  /// Triangles `tris` with boxes `boxes` (same order), `total` entries on grid g. With
  /// threads > 1 the triangles in `threads` chunks (at most 8) on the pool: each chunk counts
  /// its entries per bucket, a chunk's entries of bucket b start after those of the chunks
  /// before it, so the entries lie exactly where one thread's single pass puts them (triangle
  /// order, then cell order, within each bucket) whatever the chunks. One count per bucket
  /// and chunk (4 bytes): 8 chunks cost obl45 +65 MB of peak on 2 threads, so no more
  /// chunks than threads.
  static constexpr std::size_t kParts = 8;  ///< parallel_for runs fewer than 8 items serially
  void build(const CellGrid& g, const std::vector<std::int32_t>& tris, const std::vector<Box6>& boxes,
             const std::vector<std::pair<double, double>>& along, const std::vector<char>& is_candidate,
             std::size_t total, int threads) {
    bits = 1;
    while ((std::size_t(1) << bits) < total) ++bits;
    const std::size_t nb = std::size_t(1) << bits, n = tris.size();
    std::vector<std::array<std::int32_t, 6>>& r = ranges;
    r.resize(n);
    parallel_for(n, threads, [&](std::size_t a) { r[a] = g.range(boxes[a]); });
    start.assign(nb + 1, 0);
    if (e.capacity() < total) {  // not resize's growth: the old entries need not be copied, nor doubled
      e = std::vector<Entry>();
      e.reserve(total + total / 8);
    }
    e.resize(total);
    constexpr double inf = std::numeric_limits<double>::infinity();
    auto enter = [&](std::size_t a, std::uint32_t* fill) {
      const std::int32_t t = tris[a];
      const std::int32_t cand = is_candidate.empty() ? 0 : is_candidate[std::size_t(t)];
      const std::pair<double, double> al = along.empty() ? std::pair<double, double>{-inf, inf} : along[std::size_t(t)];
      const std::array<std::int32_t, 3> low{r[a][0], r[a][1], r[a][2]};
      CellGrid::for_each_cell(r[a], [&](std::uint64_t k) { e[fill[of(k)]++] = Entry{boxes[a], al, k, t, cand, low}; });
    };
    if (threads <= 1 || n < 64 * kParts) {
      for (std::size_t a = 0; a < n; ++a) CellGrid::for_each_cell(r[a], [&](std::uint64_t k) { ++start[of(k) + 1]; });
      for (std::size_t b = 0; b < nb; ++b) start[b + 1] += start[b];
      std::vector<std::uint32_t> fill(start.begin(), start.end() - 1);
      for (std::size_t a = 0; a < n; ++a) enter(a, fill.data());
      return;
    }
    // at[c][b]: chunk c's entries in bucket b, then where they start. (kParts items, the
    // ones past the chunks empty: parallel_for runs fewer than 8 serially.)
    const std::size_t nc = std::min<std::size_t>(std::size_t(threads), kParts);
    std::vector<std::vector<std::uint32_t>> at(nc);
    parallel_for(kParts, threads, [&](std::size_t c) {
      if (c >= nc) return;
      at[c].assign(nb, 0);
      for (std::size_t a = n * c / nc; a < n * (c + 1) / nc; ++a)
        CellGrid::for_each_cell(r[a], [&](std::uint64_t k) { ++at[c][of(k)]; });
    });
    for (std::size_t b = 0; b < nb; ++b) {
      std::uint32_t sum = 0;
      for (std::size_t c = 0; c < nc; ++c) sum += at[c][b];
      start[b + 1] = start[b] + sum;
    }
    parallel_for(kParts, threads, [&](std::size_t part) {
      for (std::size_t b = nb * part / kParts; b < nb * (part + 1) / kParts; ++b) {
        std::uint32_t run = start[b];
        for (std::size_t c = 0; c < nc; ++c) {
          const std::uint32_t k = at[c][b];
          at[c][b] = run;
          run += k;
        }
      }
    });
    parallel_for(kParts, threads, [&](std::size_t c) {
      if (c >= nc) return;
      for (std::size_t a = n * c / nc; a < n * (c + 1) / nc; ++a) enter(a, at[c].data());
    });
  }
  /// test(i, j) once for every pair of entries' triangles whose boxes meet, of which one at
  /// least is a candidate, and whose extents along the filter direction meet.
  std::size_t buckets() const { return start.empty() ? 0 : start.size() - 1; }
  template <class Test>
  void all_pairs(Test&& test) const {
    pairs_in(0, buckets(), test);
  }
  /// all_pairs restricted to the buckets [b0, b1) (a pair lies in one cell, so in one bucket).
  /// `ahead(tri, stage)` (optional) is called for the entries kAhead and 2 kAhead places
  /// after each entry (stage 1 and 0) while it is visited: the exact tests read the triangles
  /// and points of the entries at random places, and the entries' order is known ahead.
  static constexpr std::uint32_t kAhead = 16;
  template <class Test, class Ahead = std::nullptr_t>
  void pairs_in(std::size_t b0, std::size_t b1, Test&& test, Ahead&& ahead = nullptr) const {
    const std::uint32_t last = b1 > b0 ? start[b1] : 0;
    for (std::size_t b = b0; b < b1; ++b) {
      const std::uint32_t end = start[b + 1];
      for (std::uint32_t p = start[b]; p < end; ++p) {
        if constexpr (!std::is_same_v<std::decay_t<Ahead>, std::nullptr_t>) {
          if (p + 2 * kAhead < last) ahead(e[p + 2 * kAhead].tri, 0);
          if (p + kAhead < last) ahead(e[p + kAhead].tri, 1);
        }
        const Entry& P = e[p];
        for (std::uint32_t q = p + 1; q < end; ++q) {
          const Entry& Q = e[q];
          if (Q.key != P.key || !(P.candidate | Q.candidate)) continue;  // another cell; two unmoved
          if (!boxes_meet(P.box, Q.box) || CellGrid::pair_key_of_cells(P.low, Q.low) != P.key) continue;
          if (P.along.second < Q.along.first || Q.along.second < P.along.first) continue;  // disjoint along it
          test(P.tri, Q.tri);
        }
      }
    }
  }
};

/// Triangle q's extent along e, bounded outward (projection_interval of its corners).
std::pair<double, double> extent_along(const std::vector<Point3>& v, const Tri& q, const Vector3& e) {
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  for (std::int32_t c : q) {
    const auto [l, h] = projection_interval(v[std::size_t(c)], e);
    lo = std::min(lo, l);
    hi = std::max(hi, h);
  }
  return {lo, hi};
}

/// Per triangle of `t` marked in `which`: its extent along e, bounded outward.
std::vector<std::pair<double, double>> extents_along(const std::vector<Point3>& v, const std::vector<Tri>& t,
                                                     const Vector3& e, const std::vector<char>* which) {
  std::vector<std::pair<double, double>> along(t.size());
  for (std::size_t i = 0; i < t.size(); ++i)
    if (!which || (*which)[i]) along[i] = extent_along(v, t[i], e);  // else never tested
  return along;
}

/// Chunks of a loop over n items on `threads` threads: one on one thread, else up to 64 per
/// thread of at least 64 items each (the results do not depend on the count).
std::size_t chunks_for(std::size_t n, int threads) {
  return threads <= 1 ? 1 : std::max<std::size_t>(1, std::min<std::size_t>(n / 64, 64 * std::size_t(threads)));
}

/// The pairs of bk (Buckets::pairs_in) whose triangles meet improperly in s, the buckets cut
/// into chunks on the pool (a pair lies in one bucket), each chunk's pairs apart; `out` gets
/// them chunk by chunk (the caller sorts).
void bucket_defects(const Buckets& bk, const ExactSoup<CGAL::Epick>& s, int threads,
                    std::vector<std::pair<std::int32_t, std::int32_t>>& out) {
  const std::size_t nb = bk.buckets(), nc = chunks_for(nb, threads);
  std::vector<std::vector<std::pair<std::int32_t, std::int32_t>>> found(nc);
  parallel_for(nc, threads, [&](std::size_t c) {
    bk.pairs_in(
        nb * c / nc, nb * (c + 1) / nc,
        [&](std::int32_t a, std::int32_t b) {
          const std::int32_t i = std::min(a, b), j = std::max(a, b);
          if (improper_intersection(s, std::size_t(i), std::size_t(j))) found[c].emplace_back(i, j);
        },
        [&](std::int32_t t, int stage) {  // prefetch: the triangle's corners, then its points
          const auto& q = s.tris[std::size_t(t)];
          if (stage == 0) {
            __builtin_prefetch(&q);
          } else {
            for (std::size_t x : q) __builtin_prefetch(&s.points[x]);
          }
        });
  });
  for (const auto& f : found) out.insert(out.end(), f.begin(), f.end());
}

}  // namespace

std::vector<std::pair<std::int32_t, std::int32_t>> find_soup_defects_of(
    const std::vector<Point3>& v, const std::vector<Tri>& t, const std::vector<std::int32_t>& candidates,
    VertexIdentity identity, const std::optional<Vector3>& filter_direction, int threads) {
  std::vector<std::pair<std::int32_t, std::int32_t>> out;
  if (candidates.empty()) return out;
  std::vector<char> is_candidate(t.size(), 0);
  for (std::int32_t i : candidates) is_candidate[std::size_t(i)] = 1;
  // Only triangles that can meet a candidate are entered and tested.
  const std::vector<char> near = triangles_near_candidates(v, t, candidates, is_candidate);
  // Epick: only predicates on the double coordinates are evaluated (no construction), and
  // its filtered predicates are exact, so the answer is that of Epeck without the lazy
  // exact points (this runs once per fairing step on the whole mesh).
  const ExactSoup<CGAL::Epick> s(v, t, identity == VertexIdentity::equal_coordinates, &near);
  bool any = false;
  for (std::size_t i = 0; i < t.size(); ++i) {
    if (!is_candidate[i]) continue;
    if (s.degenerate[i]) out.emplace_back(std::int32_t(i), std::int32_t(i));
    else any = true;
  }
  if (!any) return out;
  // The extents along the filter direction (outward-bounded): checked before each exact
  // test, not as a fourth box dimension (that made the box search itself ~12% slower on
  // the oblique phantom, where it rejects little; measured 2026-12-14).
  std::vector<std::pair<double, double>> along;
  if (filter_direction) along = extents_along(v, t, *filter_direction, &near);
  auto exact_test = [&](std::int32_t a, std::int32_t b) {
    const std::int32_t i = std::min(a, b), j = std::max(a, b);
    if (improper_intersection(s, std::size_t(i), std::size_t(j))) out.emplace_back(i, j);
  };
  std::vector<std::int32_t> boxed;  // near, not degenerate: the triangles a pair may hold
  std::vector<Box6> boxes;
  for (std::size_t i = 0; i < t.size(); ++i)
    if (near[i] && !s.degenerate[i]) {
      boxed.push_back(std::int32_t(i));
      boxes.push_back(box_of(v, t[i]));
    }
  // The pairs of meeting boxes with a candidate, from the grid (CellGrid); box_intersection_d
  // (its sorts were ~40% of the frog's fairing, perf 2026-12-14) only when the grid cannot
  // hold the boxes.
  std::size_t total = 0;
  if (const std::optional<CellGrid> g = choose_grid(boxes, total)) {
    Buckets bk;
    bk.build(*g, boxed, boxes, along, is_candidate, total, threads);
    bucket_defects(bk, s, threads, out);  // sorted below
  } else {
    // Candidates among themselves (each pair once: a self search) and against the other
    // near triangles (bipartite).
    using Box = CGAL::Box_intersection_d::Box_with_info_d<double, 3, std::int32_t>;
    std::vector<Box> moved, rest;
    for (std::int32_t i : boxed) (is_candidate[std::size_t(i)] ? moved : rest).emplace_back(s.bbox(std::size_t(i)), i);
    auto test = [&](const Box& x, const Box& y) {
      const std::int32_t i = std::min(x.info(), y.info()), j = std::max(x.info(), y.info());
      if (!along.empty() && (along[std::size_t(i)].second < along[std::size_t(j)].first ||
                             along[std::size_t(j)].second < along[std::size_t(i)].first))
        return;  // disjoint extents along the filter direction: disjoint triangles
      exact_test(i, j);
    };
    CGAL::box_self_intersection_d(moved.begin(), moved.end(), test);
    if (!rest.empty()) CGAL::box_intersection_d(moved.begin(), moved.end(), rest.begin(), rest.end(), test);
  }
  std::sort(out.begin(), out.end());  // independent of the box search's order
  return out;
}

struct SoupDefectIndex::Impl {
  std::vector<Tri> t;
  std::optional<Vector3> filter;
  std::optional<ExactSoup<CGAL::Epick>> soup;  ///< points and degeneracy as at the last call
  std::optional<CellGrid> grid;                ///< none: box_intersection_d (non-finite input)
  Buckets base;                                ///< every non-degenerate triangle at the last rebuild
  std::vector<char> stale;                     ///< its base entries are out of date
  std::vector<char> in_overlay;                ///< it is in `overlay`, with cells range[t]
  std::unordered_map<std::uint64_t, std::vector<std::int32_t>> overlay;  ///< updated since
  std::size_t updated = 0;                     ///< triangles updated since the last rebuild
  std::vector<Box6> box;                       ///< as at the last call
  std::vector<std::array<std::int32_t, 6>> range;
  std::vector<std::pair<double, double>> along;
  std::vector<char> is_candidate;
  std::size_t rebuilds = 0;
  int threads = 1;  ///< per-triangle work, pair loops and exact tests on the pool (parallel.h)

  /// body(c, lo, hi) for c in [0, chunks), [lo, hi) the c-th of `chunks` equal parts of
  /// [0, n), on the pool. Chunk c's results go to slot c: the caller merges them in order.
  template <class F>
  void in_chunks(std::size_t n, std::size_t chunks, F&& body) const {
    parallel_for(chunks, threads, [&](std::size_t c) { body(c, n * c / chunks, n * (c + 1) / chunks); });
  }
  std::size_t chunks_for(std::size_t n) const { return meshing::chunks_for(n, threads); }

  void rebuild(const std::vector<Point3>& v) {
    ++rebuilds;
    const std::size_t T = t.size();
    // Points serially; the degeneracies (an exact collinearity test each), boxes and extents
    // per triangle on the pool.
    const std::vector<char> none(T, 0);
    soup.emplace(v, t, /*weld=*/false, &none);
    box.resize(T);
    if (filter) along.resize(T);
    parallel_for(T, threads, [&](std::size_t i) {
      soup->degenerate[i] = soup->is_degenerate(i);
      box[i] = box_of(v, t[i]);
      if (filter) along[i] = extent_along(v, t[i], *filter);
    });
    std::vector<std::int32_t> boxed;
    std::vector<Box6> boxes;
    for (std::size_t i = 0; i < T; ++i)
      if (!soup->degenerate[i]) {
        boxed.push_back(std::int32_t(i));
        boxes.push_back(box[i]);
      }
    std::size_t total = 0;
    grid = choose_grid(boxes, total);
    stale.assign(T, 0);
    in_overlay.assign(T, 0);
    overlay.clear();
    updated = 0;
    // The last rebuild's buffers are reused (their capacity kept): a new Buckets per rebuild
    // put fresh pages under its ~36 MB of entries each time (the frog every 8th slice: page
    // faults and the kernel's zeroing ~1% of the fairing, perf 2026-12-14).
    base.reset();
    if (!grid) return;
    range.resize(T);
    parallel_for(T, threads, [&](std::size_t i) { range[i] = grid->range(box[i]); });
    base.build(*grid, boxed, boxes, along, is_candidate, total, threads);
  }

  /// The pairs of base.all_pairs whose triangles meet improperly, buckets cut into chunks
  /// on the pool; `out` gets them chunk by chunk (the caller sorts).
  void base_defects(std::vector<std::pair<std::int32_t, std::int32_t>>& out) const {
    bucket_defects(base, *soup, threads, out);
  }

  std::vector<std::pair<std::int32_t, std::int32_t>> defects_of(const std::vector<Point3>& v,
                                                                const std::vector<std::int32_t>& cand) {
    std::vector<std::pair<std::int32_t, std::int32_t>> out;
    if (cand.empty()) return out;
    const std::size_t T = t.size();
    is_candidate.resize(T, 0);
    for (std::int32_t i : cand) is_candidate[std::size_t(i)] = 1;
    const bool full = !soup || !grid || 4 * (updated + cand.size()) >= T;
    if (full) {
      rebuild(v);  // base entries carry the candidate marks
      for (std::int32_t i : cand)
        if (soup->degenerate[std::size_t(i)]) out.emplace_back(i, i);
      if (grid) {
        base_defects(out);
      } else {  // non-finite coordinates: box_intersection_d, as find_soup_defects_of
        for (std::int32_t i : cand) is_candidate[std::size_t(i)] = 0;
        out = find_soup_defects_of(v, t, cand, VertexIdentity::index, filter);
        return out;
      }
    } else {
      for (std::int32_t i : cand)
        for (std::int32_t x : t[std::size_t(i)]) soup->points[std::size_t(x)] = {v[std::size_t(x)].x, v[std::size_t(x)].y, v[std::size_t(x)].z};
      for (std::int32_t i : cand) {
        const std::size_t ti = std::size_t(i);
        soup->degenerate[ti] = soup->is_degenerate(ti);
        if (soup->degenerate[ti]) out.emplace_back(i, i);
        box[ti] = box_of(v, t[ti]);
        if (filter) along[ti] = extent_along(v, t[ti], *filter);
        if (in_overlay[ti])
          CellGrid::for_each_cell(range[ti], [&](std::uint64_t k) {
            std::vector<std::int32_t>& c = overlay[k];
            const auto at = std::find(c.begin(), c.end(), i);  // always there: entered with range[ti]
            if (at != c.end()) {
              *at = c.back();
              c.pop_back();
            }
          });
        else
          ++updated;
        stale[ti] = 1;
        in_overlay[ti] = !soup->degenerate[ti];
        range[ti] = grid->range(box[ti]);
        if (in_overlay[ti]) CellGrid::for_each_cell(range[ti], [&](std::uint64_t k) { overlay[k].push_back(i); });
      }
      // Each candidate against the triangles in its cells: a pair of two candidates from the
      // smaller one only, a pair in the cell of its intersection's lowest corner only. The
      // candidates in chunks on the pool (the index is only read here).
      constexpr double inf = std::numeric_limits<double>::infinity();
      const std::size_t nc = chunks_for(cand.size());
      std::vector<std::vector<std::pair<std::int32_t, std::int32_t>>> found(nc);
      in_chunks(cand.size(), nc, [&](std::size_t chunk, std::size_t c0, std::size_t c1) {
      auto exact_test = [&](std::int32_t a, std::int32_t b) {
        const std::int32_t i = std::min(a, b), j = std::max(a, b);
        if (improper_intersection(*soup, std::size_t(i), std::size_t(j))) found[chunk].emplace_back(i, j);
      };
      for (std::size_t ci = c0; ci < c1; ++ci) {
        const std::int32_t i = cand[ci];
        const std::size_t ti = std::size_t(i);
        if (soup->degenerate[ti]) continue;
        const Box6& A = box[ti];
        const std::pair<double, double> ai = filter ? along[ti] : std::pair<double, double>{-inf, inf};
        const std::array<std::int32_t, 6>& RA = range[ti];
        auto visit = [&](std::int32_t u, const Box6& C, const std::pair<double, double>& au, const std::int32_t* lowC,
                         std::uint64_t k) {
          if (u == i || (is_candidate[std::size_t(u)] && u < i)) return;
          if (!boxes_meet(A, C) || CellGrid::pair_key_of_cells(RA, lowC) != k) return;
          if (ai.second < au.first || au.second < ai.first) return;  // disjoint along the filter direction
          exact_test(i, u);
        };
        CellGrid::for_each_cell(range[ti], [&](std::uint64_t k) {
          const std::size_t b = base.of(k);
          for (std::uint32_t p = base.start[b]; p < base.start[b + 1]; ++p) {
            const Entry& E = base.e[p];
            if (E.key == k && !stale[std::size_t(E.tri)]) visit(E.tri, E.box, E.along, E.low.data(), k);
          }
          const auto it = overlay.find(k);
          if (it != overlay.end())
            for (std::int32_t u : it->second)
              visit(u, box[std::size_t(u)], filter ? along[std::size_t(u)] : std::pair<double, double>{-inf, inf},
                    range[std::size_t(u)].data(), k);
        });
      }
      });
      for (const auto& f : found) out.insert(out.end(), f.begin(), f.end());
    }
    for (std::int32_t i : cand) is_candidate[std::size_t(i)] = 0;
    std::sort(out.begin(), out.end());
    return out;
  }
};

SoupDefectIndex::SoupDefectIndex(std::vector<Tri> t, const std::optional<Vector3>& filter_direction, int threads)
    : impl_(std::make_unique<Impl>()) {
  impl_->t = std::move(t);
  impl_->filter = filter_direction;
  impl_->threads = std::max(1, threads);
}
SoupDefectIndex::~SoupDefectIndex() = default;
SoupDefectIndex::SoupDefectIndex(SoupDefectIndex&&) noexcept = default;
SoupDefectIndex& SoupDefectIndex::operator=(SoupDefectIndex&&) noexcept = default;
std::vector<std::pair<std::int32_t, std::int32_t>> SoupDefectIndex::defects_of(const std::vector<Point3>& v,
                                                                               const std::vector<std::int32_t>& candidates) {
  return impl_->defects_of(v, candidates);
}
std::size_t SoupDefectIndex::rebuilds() const { return impl_->rebuilds; }

}  // namespace xsect::meshing
