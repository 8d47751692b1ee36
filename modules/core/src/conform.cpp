// Conforming, welded, triangulated interface mesh (internal/conform_mesh.h).
#include <CGAL/Constrained_Delaunay_triangulation_2.h>
#include <CGAL/Triangulation_structural_filtering_traits.h>
#include <CGAL/Triangulation_face_base_with_info_2.h>
#include <CGAL/Triangulation_vertex_base_with_info_2.h>
#include <gmpxx.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <deque>
#include <map>
#include <set>
#include <tuple>
#include <unordered_map>

#include "internal/conform_mesh.h"
#include "internal/diagram_parallel.h"
#include "xsect/common/errors.h"

namespace xsect::core::internal {
namespace {

using IA = CGAL::Interval_nt<false>;
using EFT = K::Exact_kernel::FT;

/// A point in homogeneous integer coordinates (x, y, z) / w, w > 0, with an interval box
/// (set_box). Comparisons, collinearity and orientations are decided by
/// integer cross-multiplication after an interval filter: no rationals (no gcd) anywhere
/// between the overlay and the rounding. The coordinates are not normalised (a point may
/// be held with any positive scale), so equality is x_p w_q == x_q w_p, never x_p == x_q.
struct Homogeneous {
  mpz_class c[3], w;
  IA a[3];
  Homogeneous() = default;
  /// From the exact rational value (one lcm of the denominators; used for points that are
  /// not intersections of three known planes, e.g. input contour vertices).
  explicit Homogeneous(const K::Point_3& p) {
    const auto& ap = CGAL::approx(p);
    if (ap.x().is_point() && ap.y().is_point() && ap.z().is_point()) {
      // A point of doubles (its approximation is exact): no lazy exact evaluation (whose
      // std::call_once costs a system call per point here).
      const EFT q[3] = {EFT(ap.x().inf()), EFT(ap.y().inf()), EFT(ap.z().inf())};
      set(q);
    } else {
      const K::Exact_kernel::Point_3& e = CGAL::exact(p);
      const EFT q[3] = {e.x(), e.y(), e.z()};
      set(q);
    }
    set_box(p);
  }
  void set(const EFT (&q)[3]) {
    w = 1;
    for (const auto& x : q) mpz_lcm(w.get_mpz_t(), w.get_mpz_t(), x.get_den_mpz_t());
    for (int i = 0; i < 3; ++i) c[i] = q[i].get_num() * (w / q[i].get_den());
  }
  /// From the cofactors of three planes (homogeneous_point); false if they are dependent.
  bool assign(std::array<mpz_class, 4>&& h, const K::Point_3& p) {
    const int s = sgn(h[3]);
    if (s == 0) return false;
    for (int i = 0; i < 3; ++i) c[i].swap(h[std::size_t(i)]);
    w.swap(h[3]);
    if (s < 0) {
      for (auto& x : c) mpz_neg(x.get_mpz_t(), x.get_mpz_t());
      mpz_neg(w.get_mpz_t(), w.get_mpz_t());
    }
    set_box(p);
    return true;
  }
  /// The box: from the integers, x/w to a few ulps (mpz_get_d_2exp truncates each mantissa
  /// to 53 bits, relative error < 2^-52 each, the division rounds once, <= 2^-53: in all
  /// < 3 * 2^-52; the box is widened by 2^-48 relative). The lazy approximation of a three-plane vertex (interval
  /// Cramer) can be far wider for nearly dependent planes, and the boxes decide the
  /// T-junction candidates; a coordinate out of the double range keeps the lazy interval.
  void set_box(const K::Point_3& p) {
    const auto& ap = CGAL::approx(p);
    const IA lazy[3] = {ap.x(), ap.y(), ap.z()};
    long ew = 0;
    const double mw = mpz_get_d_2exp(&ew, w.get_mpz_t());  // w > 0: mw in [0.5, 1)
    for (int i = 0; i < 3; ++i) {
      a[i] = lazy[i];
      if (sgn(c[i]) == 0) {
        a[i] = IA(0);
        continue;
      }
      long e = 0;
      const double m = mpz_get_d_2exp(&e, c[i].get_mpz_t());
      const long ex = e - ew;
      if (ex < -1000 || ex > 1000) continue;
      const double q = std::ldexp(m / mw, int(ex)), r = std::abs(q) * 0x1p-48;
      if (std::isfinite(q) && std::abs(q) > 1e-290) a[i] = IA(q - r, q + r);
    }
  }
  double approx(int i) const { return CGAL::to_double(a[i]); }
  /// The coordinates as CGAL::to_double of the exact rationals gives them: mpq_get_d,
  /// truncation towards zero of the value (which needs no canonical fraction: no gcd).
  std::array<double, 3> truncated() const {
    std::array<double, 3> out;
    for (int i = 0; i < 3; ++i) {
      mpq_t q;  // a read-only view of c[i] / w (numerator and denominator not owned)
      *mpq_numref(q) = *c[i].get_mpz_t();
      *mpq_denref(q) = *w.get_mpz_t();
      out[std::size_t(i)] = mpq_get_d(q);
    }
    return out;
  }
};

/// sign(p_i - q_i) for the coordinates i of two homogeneous points (interval filter, then
/// cross-multiplication).
int compare_coordinate(const Homogeneous& p, const Homogeneous& q, int i) {
  if (p.a[i].sup() < q.a[i].inf()) return -1;
  if (p.a[i].inf() > q.a[i].sup()) return 1;
  thread_local mpz_class l, r;
  mpz_mul(l.get_mpz_t(), p.c[i].get_mpz_t(), q.w.get_mpz_t());
  mpz_mul(r.get_mpz_t(), q.c[i].get_mpz_t(), p.w.get_mpz_t());
  const int c = mpz_cmp(l.get_mpz_t(), r.get_mpz_t());
  return c < 0 ? -1 : c > 0 ? 1 : 0;
}

/// Exact: the point h lies on the integer plane q.
bool on_plane(const std::array<mpz_class, 4>& q, const Homogeneous& h) {
  thread_local mpz_class acc, t;
  mpz_mul(acc.get_mpz_t(), q[3].get_mpz_t(), h.w.get_mpz_t());
  for (int i = 0; i < 3; ++i) {
    mpz_mul(t.get_mpz_t(), q[std::size_t(i)].get_mpz_t(), h.c[i].get_mpz_t());
    mpz_add(acc.get_mpz_t(), acc.get_mpz_t(), t.get_mpz_t());
  }
  return sgn(acc) == 0;
}

/// Exact: the two integer planes are the same plane (either orientation).
bool same_plane(const std::array<mpz_class, 4>& p, const std::array<mpz_class, 4>& q) {
  for (int i = 0; i < 4; ++i)
    for (int j = i + 1; j < 4; ++j)
      if (p[std::size_t(i)] * q[std::size_t(j)] != p[std::size_t(j)] * q[std::size_t(i)]) return false;
  return true;
}

/// The CDT's point: the interval box of the projected coordinates (also the doubles of
/// CGAL's inexact walk, Triangulation_2::inexact_locate) and the welded point's id.
struct CdtPoint {
  IA px, py;
  int id = -1;
  double x() const { return CGAL::to_double(px); }
  double y() const { return CGAL::to_double(py); }
};

/// Geometric traits of the constrained Delaunay triangulation of one group, in the
/// projection of its plane (CDT traits concept: points, segments, triangles, x/y order,
/// orientation, in-circle). Every predicate is an interval filter, then exact on the
/// points' homogeneous integer coordinates: the exact fallbacks (collinear points on the
/// region boundaries always fail the filter) cost a few mpz products, not CGAL::Epeck's
/// mpq arithmetic with a gcd per operation. No constructions: constraints must not cross
/// (No_constraint_intersection_requiring_constructions_tag; a crossing throws).
/// Deliberately not CGAL::Simple_homogeneous<Gmpz>: it has no filter, every test would be exact.
class CdtTraits {
 public:
  struct Data {
    const std::vector<const Homogeneous*>* h;  ///< welded point id -> coordinates
    int ax[2];                                 ///< the projected 3D axes
  };
  using Point_2 = CdtPoint;
  struct Segment_2 {
    CdtPoint s, t;
  };
  struct Triangle_2 {
    CdtPoint a, b, c;
  };
  struct Construct_point_2 {
    const Point_2& operator()(const Point_2& p) const { return p; }
  };
  struct Construct_segment_2 {
    Segment_2 operator()(const Point_2& a, const Point_2& b) const { return {a, b}; }
  };
  struct Construct_triangle_2 {
    Triangle_2 operator()(const Point_2& a, const Point_2& b, const Point_2& c) const { return {a, b, c}; }
  };
  template <int Axis>
  struct Compare_2 {
    const Data* d;
    CGAL::Comparison_result operator()(const Point_2& p, const Point_2& q) const {
      const IA &a = Axis == 0 ? p.px : p.py, &b = Axis == 0 ? q.px : q.py;
      if (a.sup() < b.inf()) return CGAL::SMALLER;
      if (a.inf() > b.sup()) return CGAL::LARGER;
      if (p.id == q.id) return CGAL::EQUAL;
      const Homogeneous &P = *(*d->h)[std::size_t(p.id)], &Q = *(*d->h)[std::size_t(q.id)];
      return CGAL::Comparison_result(compare_coordinate(P, Q, d->ax[Axis]));
    }
  };
  using Compare_x_2 = Compare_2<0>;
  using Compare_y_2 = Compare_2<1>;
  struct Orientation_2 {
    const Data* d;
    CGAL::Orientation operator()(const Point_2& p, const Point_2& q, const Point_2& r) const {
      {
        CGAL::Protect_FPU_rounding<true> guard;
        const CGAL::Uncertain<CGAL::Sign> s = CGAL::orientationC2(p.px, p.py, q.px, q.py, r.px, r.py);
        if (CGAL::is_certain(s)) return CGAL::get_certain(s);
      }
      // det [[X, Y, W]] of the three points = W_p W_q W_r * the Cartesian orientation.
      const Homogeneous &P = *(*d->h)[std::size_t(p.id)], &Q = *(*d->h)[std::size_t(q.id)],
                        &R = *(*d->h)[std::size_t(r.id)];
      const int i = d->ax[0], j = d->ax[1];
      thread_local mpz_class m, t, acc;
      auto minor = [&](const mpz_class& a, const mpz_class& b, const mpz_class& c, const mpz_class& e) {
        mpz_mul(m.get_mpz_t(), a.get_mpz_t(), b.get_mpz_t());  // m = a b - c e
        mpz_mul(t.get_mpz_t(), c.get_mpz_t(), e.get_mpz_t());
        mpz_sub(m.get_mpz_t(), m.get_mpz_t(), t.get_mpz_t());
      };
      minor(Q.c[j], R.w, Q.w, R.c[j]);
      mpz_mul(acc.get_mpz_t(), P.c[i].get_mpz_t(), m.get_mpz_t());
      minor(Q.c[i], R.w, Q.w, R.c[i]);
      mpz_submul(acc.get_mpz_t(), P.c[j].get_mpz_t(), m.get_mpz_t());
      minor(Q.c[i], R.c[j], Q.c[j], R.c[i]);
      mpz_addmul(acc.get_mpz_t(), P.w.get_mpz_t(), m.get_mpz_t());
      return CGAL::Orientation(sgn(acc));
    }
  };
  struct Side_of_oriented_circle_2 {
    const Data* d;
    CGAL::Oriented_side operator()(const Point_2& p, const Point_2& q, const Point_2& r, const Point_2& s) const {
      {
        CGAL::Protect_FPU_rounding<true> guard;
        const CGAL::Uncertain<CGAL::Oriented_side> o =
            CGAL::side_of_oriented_circleC2(p.px, p.py, q.px, q.py, r.px, r.py, s.px, s.py);
        if (CGAL::is_certain(o)) return CGAL::get_certain(o);
      }
      // Exact: all four points scaled by the product of the denominators (a uniform
      // positive scaling keeps the sign) are integer points; CGAL's own formula on mpz.
      const Homogeneous* H[4] = {(*d->h)[std::size_t(p.id)], (*d->h)[std::size_t(q.id)],
                                 (*d->h)[std::size_t(r.id)], (*d->h)[std::size_t(s.id)]};
      mpz_class x[4], y[4];
      for (int k = 0; k < 4; ++k) {
        mpz_class f = 1;
        for (int l = 0; l < 4; ++l)
          if (l != k) f *= H[l]->w;
        x[k] = H[k]->c[d->ax[0]] * f;
        y[k] = H[k]->c[d->ax[1]] * f;
      }
      return CGAL::side_of_oriented_circleC2(x[0], y[0], x[1], y[1], x[2], y[2], x[3], y[3]);
    }
  };

  explicit CdtTraits(const Data* d = nullptr) : d_(d) {}
  Construct_point_2 construct_point_2_object() const { return {}; }
  Construct_segment_2 construct_segment_2_object() const { return {}; }
  Construct_triangle_2 construct_triangle_2_object() const { return {}; }
  Compare_x_2 compare_x_2_object() const { return {d_}; }
  Compare_y_2 compare_y_2_object() const { return {d_}; }
  Orientation_2 orientation_2_object() const { return {d_}; }
  Side_of_oriented_circle_2 side_of_oriented_circle_2_object() const { return {d_}; }

 private:
  const Data* d_;
};

}  // namespace
}  // namespace xsect::core::internal

namespace CGAL {
/// The inexact walk before the exact locate, as for CGAL's own filtered kernels.
template <>
struct Triangulation_structural_filtering_traits<xsect::core::internal::CdtTraits> {
  typedef Tag_true Use_structural_filtering_tag;
};
}  // namespace CGAL

namespace xsect::core::internal {
namespace {

using Vb = CGAL::Triangulation_vertex_base_with_info_2<int, CdtTraits>;
using Fbi = CGAL::Triangulation_face_base_with_info_2<int, CdtTraits>;
using Fb = CGAL::Constrained_triangulation_face_base_2<CdtTraits, Fbi>;
using Tds = CGAL::Triangulation_data_structure_2<Vb, Fb>;
using Cdt = CGAL::Constrained_Delaunay_triangulation_2<CdtTraits, Tds,
                                                       CGAL::No_constraint_intersection_requiring_constructions_tag>;

/// Projection of a plane onto the coordinate plane of its dominant normal axis: a bijection
/// of the plane, exact. `ccw`: projected counter-clockwise = counter-clockwise around the
/// plane's normal. `axis`: the 3D axes of the projected coordinates.
struct Projection {
  int drop = 2;
  bool ccw = true;
  int axis[2] = {0, 1};
  /// For the oriented plane h of the table (its integer coefficients: no lazy arithmetic).
  Projection(OrientedPlane h, const PlaneTable& t) {
    const auto& n = t.integer(h.id);
    drop = 0;
    for (int ax = 1; ax < 3; ++ax)
      if (mpz_cmpabs(n[std::size_t(ax)].get_mpz_t(), n[std::size_t(drop)].get_mpz_t()) > 0) drop = ax;
    ccw = (sgn(n[std::size_t(drop)]) > 0) != h.flip;
    static constexpr int proj_axis[3][2] = {{1, 2}, {2, 0}, {0, 1}};
    axis[0] = proj_axis[drop][0];
    axis[1] = proj_axis[drop][1];
  }
};

/// An end point of an edge on a line: the coverage changes by `d` from the parameter of
/// point `v` (an id of the conform stage's vertex table) on.
struct LineEvent {
  int v;
  int d;
};

/// Sorts `ev` by parameter (coordinate `axis` of the points) and calls
/// `f(coverage before, coverage after, point)` once per distinct parameter (the summed
/// change of all events there); returns the final coverage.
template <class F>
int sweep_line(std::vector<LineEvent>& ev, const std::vector<Homogeneous>& h, int axis, F&& f) {
  auto cmp = [&](const LineEvent& x, const LineEvent& y) {
    return x.v == y.v ? 0 : compare_coordinate(h[std::size_t(x.v)], h[std::size_t(y.v)], axis);
  };
  std::sort(ev.begin(), ev.end(), [&](const LineEvent& x, const LineEvent& y) { return cmp(x, y) < 0; });
  int cov = 0;
  for (std::size_t i = 0; i < ev.size();) {
    std::size_t j = i;
    int delta = 0;
    while (j < ev.size() && cmp(ev[j], ev[i]) == 0) delta += ev[j++].d;
    f(cov, cov + delta, ev[i].v);
    cov += delta;
    i = j;
  }
  return cov;
}

/// A line a x + b y + c = 0 of a projection, integers, scaled so that the first nonzero of
/// a, b is positive (not normalised further).
struct LineKey {
  mpz_class a, b, c;
};

/// The lexicographic order of the rational keys (a, b, c) / (first nonzero of a, b): lines
/// with a = 0 first (their key starts with 0, the others with 1). Cross-multiplication.
struct LineLess {
  bool operator()(const LineKey& p, const LineKey& q) const {
    const bool pa = sgn(p.a) != 0, qa = sgn(q.a) != 0;
    if (pa != qa) return !pa;
    const mpz_class &sp = pa ? p.a : p.b, &sq = qa ? q.a : q.b;  // positive
    thread_local mpz_class l, r;
    auto compare = [&](const mpz_class& x, const mpz_class& y) {  // sign(x / sp - y / sq)
      mpz_mul(l.get_mpz_t(), x.get_mpz_t(), sq.get_mpz_t());
      mpz_mul(r.get_mpz_t(), y.get_mpz_t(), sp.get_mpz_t());
      return mpz_cmp(l.get_mpz_t(), r.get_mpz_t());
    };
    if (pa)
      if (const int cb = compare(p.b, q.b)) return cb < 0;
    return compare(p.c, q.c) < 0;
  }
};

/// The boundary of the union of a group's convex regions (same oriented plane, same labels):
/// every region edge adds its direction (+1/-1 along its line) to the elementary intervals
/// it covers; edges shared by two regions of the group cancel (also across T-junctions).
/// Maximal runs of equal nonzero coverage are returned as segments (their interior
/// vertices dropped: the T-junction pass re-inserts those other surfaces need).
/// `rv[i]` = the vertex-table ids of group[i]'s loop; `h` = the table.
std::vector<std::pair<int, int>> union_boundary(const std::vector<const InterfaceRegion*>& group,
                                                const std::vector<const std::vector<int>*>& rv,
                                                const std::vector<Homogeneous>& h, const Projection& pr,
                                                const std::vector<const std::array<mpz_class, 4>*>& keep_planes,
                                                std::vector<std::pair<int, int>>* kept) {
  // All keys and parameters are exact integer tests on the vertices' homogeneous
  // coordinates: equal lines and equal parameters are the rule here.
  struct Events {
    std::vector<LineEvent> ev;
    int axis = 0;  ///< the 3D coordinate that parametrises the line
  };
  std::map<LineKey, Events, LineLess> lines, kept_lines;
  // The line of an edge, and whether it is a kept contour edge, depend only on the plane
  // its edge lies on (InterfaceRegion::edge; all regions of the group are on one plane):
  // computed once per such plane, not per edge.
  struct Line {
    Events* ev;
    Events* kept;  ///< null: not on a keep plane
  };
  std::map<int, Line> by_plane;
  const int i0 = pr.axis[0], i1 = pr.axis[1];
  for (std::size_t ri = 0; ri < group.size(); ++ri) {
    const InterfaceRegion* r = group[ri];
    const std::vector<int>& ids = *rv[ri];
    const std::size_t n = ids.size();
    const bool with_planes = r->edge.size() == n;
    for (std::size_t k = 0; k < n; ++k) {
      const int p = ids[k], q = ids[(k + 1) % n];
      const Homogeneous &P = h[std::size_t(p)], &Q = h[std::size_t(q)];
      const auto known = with_planes ? by_plane.find(r->edge[k]) : by_plane.end();
      Line fresh{nullptr, nullptr};
      const Line* line = known != by_plane.end() ? &known->second : nullptr;
      if (!line) {
        bool keep = false;
        for (const auto* pl : keep_planes) keep = keep || (on_plane(*pl, P) && on_plane(*pl, Q));
        // The line through P, Q in homogeneous projected coordinates: (X, Y, W)_P x (X, Y, W)_Q.
        LineKey key{P.c[i1] * Q.w - P.w * Q.c[i1], P.w * Q.c[i0] - P.c[i0] * Q.w,
                    P.c[i0] * Q.c[i1] - P.c[i1] * Q.c[i0]};
        const bool use_y = sgn(key.a) != 0;  // not horizontal: parametrise by y
        if (sgn(use_y ? key.a : key.b) < 0) {
          key.a = -key.a;
          key.b = -key.b;
          key.c = -key.c;
        }
        const int axis = pr.axis[use_y ? 1 : 0];
        if (keep) {
          fresh.kept = &kept_lines[key];
          fresh.kept->axis = axis;
        }
        fresh.ev = &lines[std::move(key)];
        fresh.ev->axis = axis;
        line = with_planes ? &by_plane.emplace(r->edge[k], fresh).first->second : &fresh;
      }
      const int dir = compare_coordinate(P, Q, line->ev->axis) < 0 ? 1 : -1;
      if (line->kept) {
        // Kept contour edges: covered or not, whatever the direction (both sides of the
        // section plane contribute the same edge, in opposite directions).
        line->kept->ev.push_back({dir > 0 ? p : q, +1});
        line->kept->ev.push_back({dir > 0 ? q : p, -1});
      }
      if (dir > 0) {
        line->ev->ev.push_back({p, +1});
        line->ev->ev.push_back({q, -1});
      } else {
        line->ev->ev.push_back({q, -1});
        line->ev->ev.push_back({p, +1});
      }
    }
  }
  std::vector<std::pair<int, int>> out;
  for (auto& [key, e] : lines) {
    // Coverage at an elementary interval: sum over edges covering it of their direction.
    // Events of an edge: it covers [min, max]; direction +1 contributes at min (+1) and max
    // (-1); direction -1 contributes -1 at min and +1 at max (so the summed change at a
    // parameter is the coverage change there).
    int run = 0, run_start = -1;
    const int cov = sweep_line(e.ev, h, e.axis, [&](int, int next, int p) {
      if (next == run) return;
      if (run != 0) out.emplace_back(run > 0 ? run_start : p, run > 0 ? p : run_start);
      run = next;
      run_start = p;
    });
    XSECT_CHECK(cov == 0 && run == 0, "interface region edges do not close up");
  }
  // Kept contour edges as maximal straight runs, like the boundary: the vertices where the
  // group's regions merely meet on the contour (fragments of the cell decomposition, e.g.
  // planes between cells of one label passing within 1e-16 of a contour vertex) are not
  // mesh vertices; the contour's own vertices and every vertex another surface needs are
  // put back by the T-junction pass.
  for (auto& [key, e] : kept_lines) {
    int start = -1;
    sweep_line(e.ev, h, e.axis, [&](int before, int after, int p) {
      if (before == 0 && after > 0) start = p;
      if (before > 0 && after == 0) kept->emplace_back(start, p);
    });
  }
  return out;
}

/// Exact: p strictly inside the segment (a, b), a != b (interval rejection first: p's box
/// outside the segment's on some axis, or the cross product (b - a) x (p - a) certainly
/// nonzero).
/// Orientation of three homogeneous points projected on the axes (i, j): the sign of
/// det[p_i p_j p_w; q_i q_j q_w; r_i r_j r_w] (w > 0 for all: no sign correction).
int orient_projected(const Homogeneous& p, const Homogeneous& q, const Homogeneous& r, int i, int j) {
  thread_local mpz_class t, d;
  auto minor = [&](const Homogeneous& a, const Homogeneous& b, mpz_class& out, int x, int y) {
    // a_x b_y - a_y b_x with the w coordinate as index 3
    const mpz_class& ax = x == 3 ? a.w : a.c[x];
    const mpz_class& ay = y == 3 ? a.w : a.c[y];
    const mpz_class& bx = x == 3 ? b.w : b.c[x];
    const mpz_class& by = y == 3 ? b.w : b.c[y];
    mpz_mul(out.get_mpz_t(), ax.get_mpz_t(), by.get_mpz_t());
    mpz_submul(out.get_mpz_t(), ay.get_mpz_t(), bx.get_mpz_t());
  };
  // Expansion along the first row: p_i M(q, r; j, w) - p_j M(q, r; i, w) + p_w M(q, r; i, j).
  d = 0;
  minor(q, r, t, j, 3);
  mpz_addmul(d.get_mpz_t(), p.c[i].get_mpz_t(), t.get_mpz_t());
  minor(q, r, t, i, 3);
  mpz_submul(d.get_mpz_t(), p.c[j].get_mpz_t(), t.get_mpz_t());
  minor(q, r, t, i, j);
  mpz_addmul(d.get_mpz_t(), p.w.get_mpz_t(), t.get_mpz_t());
  return sgn(d);
}

/// Whether the coplanar segments (a, b) and (c, d) cross at one point inside both (not at
/// an end point, not collinear), in the projection on the axes (i, j) of their plane.
bool segments_cross(const Homogeneous& a, const Homogeneous& b, const Homogeneous& c, const Homogeneous& d, int i,
                    int j) {
  for (int k : {i, j}) {  // interval boxes first
    const double lo1 = std::min(a.a[k].inf(), b.a[k].inf()), hi1 = std::max(a.a[k].sup(), b.a[k].sup());
    const double lo2 = std::min(c.a[k].inf(), d.a[k].inf()), hi2 = std::max(c.a[k].sup(), d.a[k].sup());
    if (hi1 < lo2 || hi2 < lo1) return false;
  }
  const int o1 = orient_projected(a, b, c, i, j), o2 = orient_projected(a, b, d, i, j);
  if (o1 == 0 || o2 == 0 || o1 == o2) return false;
  const int o3 = orient_projected(c, d, a, i, j), o4 = orient_projected(c, d, b, i, j);
  return o3 != 0 && o4 != 0 && o3 != o4;
}

bool strictly_inside_segment(const Homogeneous& a, const Homogeneous& b, const Homogeneous& p) {
  for (int i = 0; i < 3; ++i) {
    const double lo = std::min(a.a[i].inf(), b.a[i].inf()), hi = std::max(a.a[i].sup(), b.a[i].sup());
    if (p.a[i].sup() < lo || p.a[i].inf() > hi) return false;
  }
  {
    CGAL::Protect_FPU_rounding<true> guard;
    const IA u[3] = {b.a[0] - a.a[0], b.a[1] - a.a[1], b.a[2] - a.a[2]};
    const IA v[3] = {p.a[0] - a.a[0], p.a[1] - a.a[1], p.a[2] - a.a[2]};
    for (int i = 0; i < 3; ++i) {
      const IA c = u[(i + 1) % 3] * v[(i + 2) % 3] - u[(i + 2) % 3] * v[(i + 1) % 3];
      if (c.inf() > 0 || c.sup() < 0) return false;
    }
  }
  // u = (b - a) * wa * wb, v = (p - a) * wa * wp: same directions, positive factors.
  // Reused temporaries (no allocation once grown); one set per thread.
  thread_local mpz_class u[3], v[3], l, r;
  for (int i = 0; i < 3; ++i) {
    mpz_mul(u[i].get_mpz_t(), b.c[i].get_mpz_t(), a.w.get_mpz_t());
    mpz_submul(u[i].get_mpz_t(), a.c[i].get_mpz_t(), b.w.get_mpz_t());
    mpz_mul(v[i].get_mpz_t(), p.c[i].get_mpz_t(), a.w.get_mpz_t());
    mpz_submul(v[i].get_mpz_t(), a.c[i].get_mpz_t(), p.w.get_mpz_t());
  }
  for (int i = 0; i < 3; ++i) {
    mpz_mul(l.get_mpz_t(), u[(i + 1) % 3].get_mpz_t(), v[(i + 2) % 3].get_mpz_t());
    mpz_mul(r.get_mpz_t(), u[(i + 2) % 3].get_mpz_t(), v[(i + 1) % 3].get_mpz_t());
    if (mpz_cmp(l.get_mpz_t(), r.get_mpz_t()) != 0) return false;
  }
  // Collinear: p = a + t (b - a) with t = (v_i / (wa wp)) / (u_i / (wa wb)) on an axis
  // where u_i != 0; strictly inside iff 0 < t < 1, i.e. v_i wb has u_i's sign and
  // |v_i wb| < |u_i wp|.
  int ax = 0;
  while (ax < 3 && sgn(u[ax]) == 0) ++ax;
  XSECT_CHECK(ax < 3, "degenerate boundary segment");
  mpz_mul(l.get_mpz_t(), v[ax].get_mpz_t(), b.w.get_mpz_t());  // vt
  mpz_mul(r.get_mpz_t(), u[ax].get_mpz_t(), p.w.get_mpz_t());  // ut
  if (sgn(l) != sgn(r)) return false;
  return sgn(r) > 0 ? mpz_cmp(l.get_mpz_t(), r.get_mpz_t()) < 0 : mpz_cmp(l.get_mpz_t(), r.get_mpz_t()) > 0;
}

/// The splitmix64 finalizer: every bit of x moves every bit of the result.
std::uint64_t mix64(std::uint64_t x) {
  x ^= x >> 30;
  x *= 0xbf58476d1ce4e5b9ull;
  x ^= x >> 27;
  x *= 0x94d049bb133111ebull;
  return x ^ (x >> 31);
}

/// Open addressing with linear probing, key -> int, for the vertex table's lookups (one per
/// region vertex: millions at 100 sections). std::unordered_map allocated and later freed a
/// node per entry: ~0.4 s serial there, mostly cache misses. `empty` is a key never used.
template <class Key, class Hash>
class FlatIndex {
 public:
  FlatIndex(std::size_t expected, Key empty) : empty_(empty) { rehash(std::max<std::size_t>(16, 2 * expected)); }
  /// (value, true) for a new key with `value`, or (the key's value, false).
  std::pair<int*, bool> emplace(const Key& key, int value) {
    if (2 * (size_ + 1) > keys_.size()) rehash(2 * keys_.size());
    std::size_t i = Hash()(key) & mask_;
    for (; !(keys_[i] == empty_); i = (i + 1) & mask_)
      if (keys_[i] == key) return {&values_[i], false};
    keys_[i] = key;
    values_[i] = value;
    ++size_;
    return {&values_[i], true};
  }

 private:
  void rehash(std::size_t want) {
    std::size_t cap = 16;
    while (cap < want) cap <<= 1;
    std::vector<Key> keys(cap, empty_);
    std::vector<int> values(cap);
    mask_ = cap - 1;
    for (std::size_t j = 0; j < keys_.size(); ++j)
      if (!(keys_[j] == empty_)) {
        std::size_t i = Hash()(keys_[j]) & mask_;
        while (!(keys[i] == empty_)) i = (i + 1) & mask_;
        keys[i] = keys_[j];
        values[i] = values_[j];
      }
    keys_.swap(keys);
    values_.swap(values);
  }
  Key empty_;
  std::vector<Key> keys_;
  std::vector<int> values_;
  std::size_t mask_ = 0, size_ = 0;
};

/// Uniform grid over approximate vertex positions, for the T-junction search.
struct Grid {
  double lo[3], cell[3];
  int n[3];
  std::vector<std::vector<int>> bins;

  int coord(double x, int axis) const {
    const int i = static_cast<int>(std::floor((x - lo[axis]) / cell[axis]));
    return std::clamp(i, 0, n[axis] - 1);
  }
  const std::vector<int>& bin(int i, int j, int k) const { return bins[(k * n[1] + j) * n[0] + i]; }
};

}  // namespace

ExactMesh conform_exact(const std::vector<InterfaceRegion>& regions, const PlaneTable& planes,
                        int threads, const Progress& progress,
                        const std::vector<std::vector<const K::Plane_3*>>& keep_planes,
                        const std::vector<K::Point_3>& contour_vertices,
                        const std::vector<std::size_t>& contour_ring_ends) {
  // 0. The vertex table: every distinct point of the regions in homogeneous integer
  //    coordinates from three planes through it: the region's plane and its two edges'
  //    planes (InterfaceRegion::edge), no rational arithmetic. One entry per lazy rep, and
  //    one per set of three independent planes (the same point however many cells and
  //    regions hold it; 36,146 reps -> 21,848 entries on the oblique phantom); the same
  //    geometric point may still have several entries, welded in step 3. A point whose
  //    planes are unknown or dependent (two collinear edges) takes its exact value, one
  //    entry per rep.
  std::vector<std::vector<int>> rv(regions.size());
  std::vector<K::Point_3> vpoint;
  struct Source {
    int region, k;
  };
  std::vector<Source> vsource;
  auto rep_of = [](const K::Point_3& p) { return static_cast<const CGAL::Handle&>(p).for_compact_container(); };
  auto planes_of = [&](const InterfaceRegion& r, std::size_t k) {
    const std::size_t n = r.loop.size();
    std::array<int, 3> t{r.plane.id, r.edge[(k + n - 1) % n], r.edge[k]};
    std::sort(t.begin(), t.end());
    return t;
  };
  struct TripleHash {
    std::size_t operator()(const std::array<int, 3>& t) const {
      return std::size_t(mix64((mix64(std::uint32_t(t[0])) ^ std::uint32_t(t[1])) * 0x9E3779B97F4A7C15ull ^ std::uint32_t(t[2])));
    }
  };
  struct RepHash {
    std::size_t operator()(const void* p) const { return std::size_t(mix64(std::uint64_t(reinterpret_cast<std::uintptr_t>(p)))); }
  };
  FlatIndex<const void*, RepHash> by_rep(regions.size() * 2, nullptr);
  FlatIndex<std::array<int, 3>, TripleHash> by_planes(regions.size(), {-1, -1, -1});
  for (std::size_t ri = 0; ri < regions.size(); ++ri) {
    const InterfaceRegion& r = regions[ri];
    const bool with_planes = r.edge.size() == r.loop.size();
    rv[ri].reserve(r.loop.size());
    for (std::size_t k = 0; k < r.loop.size(); ++k) {
      const auto [it, fresh] = by_rep.emplace(rep_of(r.loop[k]), -1);
      if (fresh) {
        const auto [jt, new_planes] =
            with_planes ? by_planes.emplace(planes_of(r, k), int(vpoint.size())) : std::pair<int*, bool>{nullptr, true};
        if (new_planes) {
          vpoint.push_back(r.loop[k]);
          vsource.push_back({int(ri), int(k)});
        }
        *it = with_planes ? *jt : int(vpoint.size()) - 1;
      }
      rv[ri].push_back(*it);
    }
  }
  std::size_t nregion_vertices = vpoint.size();
  std::vector<Homogeneous> hv(nregion_vertices);
  std::vector<char> dependent(nregion_vertices, 0);
  parallel_for(nregion_vertices, threads, [&](std::size_t i) {
    const InterfaceRegion& r = regions[std::size_t(vsource[i].region)];
    const std::size_t n = r.loop.size(), k = std::size_t(vsource[i].k);
    if (r.edge.size() == n &&
        hv[i].assign(homogeneous_point({r.plane.id, r.edge[(k + n - 1) % n], r.edge[k]}, planes), vpoint[i]))
      return;
    dependent[i] = r.edge.size() == n;  // shared by plane set, but not one point
    hv[i] = Homogeneous(vpoint[i]);
  });
  vsource.clear();
  if (std::find(dependent.begin(), dependent.end(), 1) != dependent.end()) {
    // Reps sharing a dependent plane set: each its own entry (its exact value). Rare.
    std::unordered_map<const void*, int> own;
    for (std::size_t ri = 0; ri < regions.size(); ++ri)
      for (std::size_t k = 0; k < regions[ri].loop.size(); ++k) {
        int& id = rv[ri][k];
        const K::Point_3& p = regions[ri].loop[k];
        if (std::size_t(id) >= dependent.size() || !dependent[std::size_t(id)] || rep_of(p) == rep_of(vpoint[std::size_t(id)]))
          continue;
        const auto [it, fresh] = own.emplace(rep_of(p), int(vpoint.size()));
        if (fresh) {
          vpoint.push_back(p);
          hv.emplace_back(p);
        }
        id = it->second;
      }
    nregion_vertices = vpoint.size();
  }
  for (const K::Point_3& p : contour_vertices) {  // ids nregion_vertices + k
    vpoint.push_back(p);
    hv.emplace_back();
  }
  parallel_for(contour_vertices.size(), threads,
               [&](std::size_t k) { hv[nregion_vertices + k] = Homogeneous(contour_vertices[k]); });

  // Keep planes as exact integer planes (a few dozen distinct section planes).
  std::map<const K::Plane_3*, std::array<mpz_class, 4>> keep_integer;
  for (const auto& ks : keep_planes)
    for (const K::Plane_3* q : ks)
      if (!keep_integer.count(q)) keep_integer.emplace(q, integer_coefficients(CGAL::exact(*q)));

  // 1. Groups: same oriented plane, same (front, back) labels.
  std::map<std::tuple<int, bool, std::int32_t, std::int32_t>, std::vector<std::size_t>> by_key;
  for (std::size_t ri = 0; ri < regions.size(); ++ri) {
    const auto& r = regions[ri];
    by_key[{r.plane.id, r.plane.flip, r.front, r.back}].push_back(ri);
  }
  std::vector<std::vector<const InterfaceRegion*>> groups;
  std::vector<std::vector<const std::vector<int>*>> group_rv;
  groups.reserve(by_key.size());
  group_rv.reserve(by_key.size());
  for (auto& [k, g] : by_key) {
    groups.emplace_back();
    group_rv.emplace_back();
    for (std::size_t ri : g) {
      groups.back().push_back(&regions[ri]);
      group_rv.back().push_back(&rv[ri]);
    }
  }
  by_key.clear();

  // 2. Boundary of each group's union (internal fragment edges cancel).
  std::vector<std::vector<std::pair<int, int>>> bnd(groups.size()), kept(groups.size());
  parallel_for(groups.size(), threads, [&](std::size_t gi) {
    const Projection pr(groups[gi][0]->plane, planes);
    const std::size_t id = std::size_t(groups[gi][0]->plane.id);
    std::vector<const std::array<mpz_class, 4>*> keep;
    if (id < keep_planes.size())
      for (const K::Plane_3* q : keep_planes[id]) {
        const auto& qi = keep_integer.at(q);
        // A group on the section plane itself keeps nothing extra (its edges are all on it).
        if (!same_plane(qi, planes.integer(int(id)))) keep.push_back(&qi);
      }
    bnd[gi] = union_boundary(groups[gi], group_rv[gi], hv, pr, keep, &kept[gi]);
  });
  progress("conform", 0.2);

  // 2b. Crossings: a kept contour edge may cross another kept edge or the boundary of its
  //     group at a point that is no vertex of either (two sections' contours with edges on
  //     one prism plane, crossing on the line where the sections meet: frog, 3 orthogonal
  //     frames). The crossing point (exact) is added like an input contour vertex: the
  //     T-junction pass splits both segments there, so the CDT's constraints meet in a
  //     vertex instead of crossing.
  std::vector<K::Point_3> crossings;
  {
    std::vector<std::vector<K::Point_3>> found(groups.size());
    parallel_for(groups.size(), threads, [&](std::size_t gi) {
      if (kept[gi].empty()) return;
      const Projection pr(groups[gi][0]->plane, planes);
      const int i = pr.axis[0], j = pr.axis[1];
      for (std::size_t k = 0; k < kept[gi].size(); ++k) {
        const auto [a, b] = kept[gi][k];
        auto test = [&](int c, int d) {
          if (c == a || c == b || d == a || d == b) return;
          const Homogeneous &A = hv[std::size_t(a)], &B = hv[std::size_t(b)], &C = hv[std::size_t(c)],
                            &D = hv[std::size_t(d)];
          if (!segments_cross(A, B, C, D, i, j)) return;
          const auto x = CGAL::intersection(K::Line_3(vpoint[std::size_t(a)], vpoint[std::size_t(b)]),
                                            K::Line_3(vpoint[std::size_t(c)], vpoint[std::size_t(d)]));
          const K::Point_3* p = x ? boost::get<K::Point_3>(&*x) : nullptr;
          XSECT_CHECK(p != nullptr, "crossing interface segments without an intersection point");
          found[gi].push_back(*p);
        };
        for (std::size_t m = k + 1; m < kept[gi].size(); ++m) test(kept[gi][m].first, kept[gi][m].second);
        for (const auto& [c, d] : bnd[gi]) test(c, d);
      }
    });
    for (auto& f : found) crossings.insert(crossings.end(), f.begin(), f.end());
  }
  const std::size_t crossing_base = vpoint.size();  // hv ids of the crossing points
  for (const K::Point_3& p : crossings) {
    vpoint.push_back(p);
    hv.emplace_back(p);
  }

  // 3. Weld the segment end points on exact coordinates (ids in order of first use; then
  //    the input contour vertices that are no end point, ids npts + k, candidates for the
  //    T-junction pass below: only those strictly inside some segment become mesh points).
  //    Equal points have equal truncated doubles (a function of the exact value): the used
  //    vertices are bucketed by a hash of them, and on the pool each bucket, sorted by those
  //    doubles and then by first use, finds for every vertex the first used vertex exactly
  //    equal to it (exact tests only within a run of equal doubles). The ids are then given
  //    in one serial pass in order of use, as the exact map of all vertices did serially.
  std::vector<std::size_t> n_boundary(groups.size());  // segs[gi][0 .. n) are boundary
  for (std::size_t gi = 0; gi < groups.size(); ++gi) {
    n_boundary[gi] = bnd[gi].size();
    bnd[gi].insert(bnd[gi].end(), kept[gi].begin(), kept[gi].end());
  }
  kept.clear();
  std::vector<int> first(vpoint.size(), -1);  // vertex-table id -> position of first use
  std::vector<int> used;                      // vertex-table ids in order of first use
  {
    int pos = 0;
    auto use = [&](int v) {
      if (first[std::size_t(v)] < 0) {
        first[std::size_t(v)] = pos;
        used.push_back(v);
      }
      ++pos;
    };
    for (std::size_t gi = 0; gi < groups.size(); ++gi)
      for (const auto& [a, b] : bnd[gi]) {
        use(a);
        use(b);
      }
    for (std::size_t k = 0; k < contour_vertices.size(); ++k) use(int(nregion_vertices + k));
    for (std::size_t k = 0; k < crossings.size(); ++k) use(int(crossing_base + k));
  }
  std::vector<std::array<double, 3>> trunc(vpoint.size());  // of the used vertices
  parallel_for(used.size(), threads, [&](std::size_t k) { trunc[std::size_t(used[k])] = hv[std::size_t(used[k])].truncated(); });
  std::vector<int> rep(vpoint.size(), -1);  // used vertex -> first used vertex exactly equal
  {
    constexpr std::size_t kBuckets = 256;
    auto bucket_of = [&](int v) {
      std::uint64_t h = 0;
      for (double x : trunc[std::size_t(v)]) {
        std::uint64_t bits;
        std::memcpy(&bits, &x, sizeof bits);
        h = (h ^ bits) * 0x9E3779B97F4A7C15ull;
      }
      return std::size_t(h >> 56) % kBuckets;
    };
    std::vector<std::vector<int>> buckets(kBuckets);
    for (int v : used) buckets[bucket_of(v)].push_back(v);  // in order of first use
    parallel_for(kBuckets, threads, [&](std::size_t bi) {
      std::vector<int>& b = buckets[bi];
      std::stable_sort(b.begin(), b.end(), [&](int p, int q) { return trunc[std::size_t(p)] < trunc[std::size_t(q)]; });
      std::vector<int> reps;  // distinct points of the current run of equal doubles
      for (std::size_t i = 0; i < b.size(); ++i) {
        if (i == 0 || trunc[std::size_t(b[i])] != trunc[std::size_t(b[i - 1])]) reps.clear();
        const Homogeneous& p = hv[std::size_t(b[i])];
        int r = -1;
        for (int q : reps)
          if (compare_coordinate(p, hv[std::size_t(q)], 0) == 0 && compare_coordinate(p, hv[std::size_t(q)], 1) == 0 &&
              compare_coordinate(p, hv[std::size_t(q)], 2) == 0) {
            r = q;
            break;
          }
        if (r < 0) reps.push_back(r = b[i]);  // the run is in order of first use
        rep[std::size_t(b[i])] = r;
      }
    });
  }
  std::vector<int> weld(vpoint.size(), -1);  // first used vertex of a class -> welded id
  std::vector<int> pv;                       // welded id -> vertex-table id
  std::vector<std::vector<std::pair<int, int>>> segs(groups.size());
  auto weld_id = [&](int v) {
    int& w = weld[std::size_t(rep[std::size_t(v)])];
    if (w < 0) {
      w = static_cast<int>(pv.size());
      pv.push_back(rep[std::size_t(v)]);
    }
    return w;
  };
  for (std::size_t gi = 0; gi < groups.size(); ++gi) {
    segs[gi].reserve(bnd[gi].size());
    for (const auto& [a, b] : bnd[gi]) {
      const int ia = weld_id(a);
      segs[gi].emplace_back(ia, weld_id(b));
    }
  }
  const std::size_t npts = pv.size();
  std::vector<int> extra;                 // vertex-table ids
  std::vector<char> extra_contour;        // extra[k] is an input contour vertex (else a crossing)
  std::vector<char> is_contour(npts, 0);  // welded points that are input contour vertices
  std::vector<int> contour_cand(contour_vertices.size());  // candidate id of each (below)
  for (std::size_t k = 0; k < contour_vertices.size(); ++k) {
    const int v = int(nregion_vertices + k), r = rep[std::size_t(v)];
    if (r == v) {  // first of its class: no end point
      contour_cand[k] = int(npts + extra.size());
      extra.push_back(v);
      extra_contour.push_back(1);
    } else if (weld[std::size_t(r)] >= 0) {
      is_contour[std::size_t(weld[std::size_t(r)])] = 1;
      contour_cand[k] = weld[std::size_t(r)];
    } else {
      contour_cand[k] = -1;  // equal to an earlier contour vertex: resolved below
    }
  }
  {
    std::unordered_map<int, int> extra_id;  // vertex-table id -> candidate id
    for (std::size_t k = 0; k < extra.size(); ++k) extra_id.emplace(extra[k], int(npts + k));
    for (std::size_t k = 0; k < contour_vertices.size(); ++k)
      if (contour_cand[k] < 0) contour_cand[k] = extra_id.at(rep[nregion_vertices + k]);
  }
  for (std::size_t k = 0; k < crossings.size(); ++k) {  // (2b): candidates like contour vertices
    const int v = int(crossing_base + k);
    if (rep[std::size_t(v)] == v) {  // else equal to an end point or an earlier candidate
      extra.push_back(v);
      extra_contour.push_back(0);
    }
  }
  bnd.clear();
  if (pv.empty()) {
    progress("conform", 1.0);
    return {};
  }

  // 4. T-junctions: welded points (and input contour vertices) strictly inside a segment
  //    split it.
  const std::size_t ncand = npts + extra.size();
  std::vector<const Homogeneous*> hom(ncand);
  for (std::size_t i = 0; i < ncand; ++i)
    hom[i] = &hv[std::size_t(i < npts ? pv[i] : extra[i - npts])];
  std::vector<std::array<double, 3>> approx(ncand);
  double lo[3] = {HUGE_VAL, HUGE_VAL, HUGE_VAL}, hi[3] = {-HUGE_VAL, -HUGE_VAL, -HUGE_VAL};
  for (std::size_t i = 0; i < ncand; ++i) {
    approx[i] = {hom[i]->approx(0), hom[i]->approx(1), hom[i]->approx(2)};
    if (i >= npts) continue;  // the grid spans the segments; farther candidates clamp to it
    for (int a = 0; a < 3; ++a) {
      lo[a] = std::min(lo[a], approx[i][a]);
      hi[a] = std::max(hi[a], approx[i][a]);
    }
  }
  Grid g;
  const int per_axis = std::clamp(static_cast<int>(std::cbrt(double(npts))), 1, 128);
  double extent = 0;
  for (int a = 0; a < 3; ++a) extent = std::max(extent, hi[a] - lo[a]);
  // The grid only selects candidates; the search box is padded generously (approximate
  // coordinates) and every candidate is decided by exact predicates.
  const double pad = 1e-9 * (extent + 1.0);
  for (int a = 0; a < 3; ++a) {
    g.lo[a] = lo[a];
    g.n[a] = per_axis;
    g.cell[a] = std::max((hi[a] - lo[a]) / per_axis, pad);
  }
  g.bins.resize(std::size_t(g.n[0]) * g.n[1] * g.n[2]);
  for (std::size_t i = 0; i < ncand; ++i)
    g.bins[(g.coord(approx[i][2], 2) * g.n[1] + g.coord(approx[i][1], 1)) * g.n[0] + g.coord(approx[i][0], 0)]
        .push_back(static_cast<int>(i));
  // The candidates strictly inside the segment (a, b) of candidates, ordered from a to b.
  auto inside_segment = [&](int a, int b) {
    std::vector<int> on;
    int i0[3], i1[3];
    for (int ax = 0; ax < 3; ++ax) {
      i0[ax] = g.coord(std::min(approx[a][ax], approx[b][ax]) - pad, ax);
      i1[ax] = g.coord(std::max(approx[a][ax], approx[b][ax]) + pad, ax);
    }
    const double d[3] = {approx[b][0] - approx[a][0], approx[b][1] - approx[a][1], approx[b][2] - approx[a][2]};
    const double len2 = d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
    for (int z = i0[2]; z <= i1[2]; ++z)
      for (int y = i0[1]; y <= i1[1]; ++y)
        for (int x = i0[0]; x <= i1[0]; ++x)
          for (int p : g.bin(x, y, z)) {
            if (p == a || p == b) continue;
            const double w[3] = {approx[p][0] - approx[a][0], approx[p][1] - approx[a][1], approx[p][2] - approx[a][2]};
            const double c[3] = {d[1] * w[2] - d[2] * w[1], d[2] * w[0] - d[0] * w[2], d[0] * w[1] - d[1] * w[0]};
            const double c2 = c[0] * c[0] + c[1] * c[1] + c[2] * c[2];
            if (c2 > len2 * 1e4 * pad * pad) continue;  // candidate filter only (see above)
            if (strictly_inside_segment(*hom[std::size_t(a)], *hom[std::size_t(b)], *hom[std::size_t(p)]))
              on.push_back(p);
          }
    if (on.size() > 1) {
      // Order along a -> b: on an axis where b differs from a, by the coordinate times
      // the direction's sign (integer cross-multiplication; the points are distinct).
      const Homogeneous &A = *hom[std::size_t(a)], &B = *hom[std::size_t(b)];
      int ax = 0, dir = 0;
      for (; ax < 3; ++ax)
        if ((dir = compare_coordinate(B, A, ax)) != 0) break;
      std::sort(on.begin(), on.end(), [&](int p, int q) {
        const int c = compare_coordinate(*hom[std::size_t(p)], *hom[std::size_t(q)], ax);
        return dir > 0 ? c < 0 : c > 0;
      });
    }
    return on;
  };
  std::vector<std::vector<std::vector<int>>> chains(groups.size());
  parallel_for(groups.size(), threads, [&](std::size_t gi) {
    for (const auto& [a, b] : segs[gi]) {
      std::vector<int> ch{a};
      const std::vector<int> on = inside_segment(a, b);
      ch.insert(ch.end(), on.begin(), on.end());
      ch.push_back(b);
      chains[gi].push_back(std::move(ch));
    }
  });
  // The same along every input contour edge (closed rings of contour_vertices): the mesh
  // points on it, in order, for ExactMesh::contour_edges (the edges between them are mesh
  // edges: the exact mesh covers every contour edge, and has no T-junctions).
  std::vector<std::pair<std::size_t, std::size_t>> contour_segs;  // contour vertex numbers
  for (std::size_t r = 0, start = 0; r < contour_ring_ends.size(); start = contour_ring_ends[r++])
    for (std::size_t k = start; k < contour_ring_ends[r]; ++k)
      contour_segs.emplace_back(k, k + 1 < contour_ring_ends[r] ? k + 1 : start);
  std::vector<std::vector<int>> contour_chains(contour_segs.size());
  parallel_for(contour_segs.size(), threads, [&](std::size_t i) {
    const int a = contour_cand[contour_segs[i].first], b = contour_cand[contour_segs[i].second];
    if (a == b) return;  // a repeated input vertex (validation allows none; nothing to keep)
    std::vector<int>& ch = contour_chains[i];
    ch.push_back(a);
    const std::vector<int> on = inside_segment(a, b);
    ch.insert(ch.end(), on.begin(), on.end());
    ch.push_back(b);
  });
  // Contour vertices used by some chain become points (in candidate order: deterministic).
  {
    std::vector<int> id(extra.size(), -1);
    for (const auto& cs : chains)
      for (const auto& ch : cs)
        for (int p : ch)
          if (std::size_t(p) >= npts) id[std::size_t(p) - npts] = 0;
    for (std::size_t k = 0; k < extra.size(); ++k)
      if (id[k] == 0) {
        id[k] = static_cast<int>(pv.size());
        pv.push_back(extra[k]);
        is_contour.push_back(extra_contour[k]);
      }
    for (auto& cs : chains)
      for (auto& ch : cs)
        for (int& p : ch)
          if (std::size_t(p) >= npts) p = id[std::size_t(p) - npts];
    // Contour chains: candidates that are no mesh point are no mesh vertex either.
    for (auto& ch : contour_chains) {
      for (int& p : ch)
        if (std::size_t(p) >= npts) p = id[std::size_t(p) - npts];
      ch.erase(std::remove(ch.begin(), ch.end(), -1), ch.end());
    }
    extra.clear();
  }
  hom.resize(pv.size());
  for (std::size_t i = npts; i < pv.size(); ++i) hom[i] = &hv[std::size_t(pv[i])];
  progress("conform", 0.4);

  // 5. Constrained Delaunay triangulation of each group's polygons with holes; inside =
  //    odd nesting level (flood fill from the infinite face across constrained edges).
  std::vector<std::vector<meshing::Tri>> tris(groups.size());
  parallel_for(groups.size(), threads, [&](std::size_t gi) {
    const Projection pr(groups[gi][0]->plane, planes);
    const CdtTraits::Data data{&hom, {pr.axis[0], pr.axis[1]}};
    Cdt cdt{CdtTraits(&data)};
    std::unordered_map<int, Cdt::Vertex_handle> vh;
    auto vertex = [&](int id) {
      auto it = vh.find(id);
      if (it != vh.end()) return it->second;
      const Homogeneous& h = *hom[std::size_t(id)];
      Cdt::Vertex_handle v = cdt.insert(CdtPoint{h.a[pr.axis[0]], h.a[pr.axis[1]], id});
      v->info() = id;
      vh.emplace(id, v);
      return v;
    };
    // Sub-segments of the union boundary toggle the nesting level; kept contour edges
    // inside the union are constraints that do not.
    std::set<std::pair<int, int>> boundary;
    for (std::size_t c = 0; c < chains[gi].size(); ++c) {
      const auto& ch = chains[gi][c];
      for (std::size_t k = 0; k + 1 < ch.size(); ++k) {
        Cdt::Vertex_handle va = vertex(ch[k]), vb = vertex(ch[k + 1]);
        try {
          cdt.insert_constraint(va, vb);
        } catch (const std::exception& e) {  // CGAL: two boundary segments of one group cross
          const InterfaceRegion& r0 = *groups[gi][0];
          throw InternalError("internal error: interface group (labels " + std::to_string(r0.back) + "|" +
                              std::to_string(r0.front) + ", section " + std::to_string(r0.owner) +
                              "): boundary segments cross in the CDT (" + e.what() + ")");
        }
        if (c < n_boundary[gi]) boundary.emplace(std::min(ch[k], ch[k + 1]), std::max(ch[k], ch[k + 1]));
      }
    }
    auto toggles = [&](Cdt::Face_handle f, int i) {
      const int a = f->vertex(Cdt::ccw(i))->info(), b = f->vertex(Cdt::cw(i))->info();
      return boundary.count({std::min(a, b), std::max(a, b)}) > 0;
    };
    XSECT_CHECK(cdt.number_of_vertices() == vh.size(),
                "interface boundaries of one group cross (Steiner points in the CDT)");
    for (auto f = cdt.all_faces_begin(); f != cdt.all_faces_end(); ++f) f->info() = -1;
    std::deque<Cdt::Face_handle> border{cdt.infinite_face()};
    cdt.infinite_face()->info() = 0;
    std::deque<Cdt::Face_handle> level_q;
    // Breadth-first by level: fill level L without crossing constraints, queue the faces
    // across constraints for level L + 1.
    while (!border.empty()) {
      Cdt::Face_handle s = border.front();
      border.pop_front();
      const int lvl = s->info();
      std::deque<Cdt::Face_handle> q{s};
      while (!q.empty()) {
        Cdt::Face_handle f = q.front();
        q.pop_front();
        for (int i = 0; i < 3; ++i) {
          Cdt::Face_handle nb = f->neighbor(i);
          if (nb->info() != -1) continue;
          if (cdt.is_constrained({f, i}) && toggles(f, i)) continue;
          nb->info() = lvl;
          q.push_back(nb);
        }
      }
      // faces across constraints from this component
      if (border.empty()) {
        for (auto f = cdt.all_faces_begin(); f != cdt.all_faces_end(); ++f) {
          if (f->info() != -1) continue;
          for (int i = 0; i < 3; ++i) {
            Cdt::Face_handle nb = f->neighbor(i);
            if (nb->info() >= 0 && cdt.is_constrained({f, i}) && toggles(f, i)) {
              f->info() = nb->info() + 1;
              border.push_back(f);
              break;
            }
          }
        }
      }
    }
    for (auto f = cdt.finite_faces_begin(); f != cdt.finite_faces_end(); ++f) {
      XSECT_CHECK(f->info() >= 0, "interface triangle not reached by the nesting fill");
      if (f->info() % 2 == 0) continue;
      const int i = f->vertex(0)->info(), j = f->vertex(1)->info(), k = f->vertex(2)->info();
      tris[gi].push_back(pr.ccw ? meshing::Tri{i, j, k} : meshing::Tri{i, k, j});
    }
  });
  progress("conform", 0.8);

  // 6. The exact mesh; rounding to doubles is rounding.cpp.
  ExactMesh em;
  em.points.reserve(pv.size());
  for (int v : pv) em.points.push_back(vpoint[std::size_t(v)]);
  em.doubles.resize(pv.size());
  for (std::size_t i = 0; i < pv.size(); ++i) em.doubles[i] = trunc[std::size_t(pv[i])];
  em.contour = std::move(is_contour);
  for (std::size_t i = 0; i < contour_chains.size(); ++i)
    for (std::size_t k = 0; k + 1 < contour_chains[i].size(); ++k)
      em.contour_edges.push_back({contour_chains[i][k], contour_chains[i][k + 1], int(i)});
  em.groups.resize(groups.size());
  for (std::size_t gi = 0; gi < groups.size(); ++gi) {
    const InterfaceRegion& r0 = *groups[gi][0];
    ExactGroup& eg = em.groups[gi];
    eg.plane = planes.oriented(r0.plane);
    eg.front = r0.front;
    eg.back = r0.back;
    eg.owner = r0.owner;
    eg.tris = std::move(tris[gi]);
  }
  progress("conform", 1.0);
  return em;
}

meshing::InterfaceMesh conform_mesh(const std::vector<InterfaceRegion>& regions,
                                    const PlaneTable& planes, int threads,
                                    const Progress& progress, RoundingReport* report,
                                    const std::vector<std::vector<const K::Plane_3*>>& keep_planes,
                                    const std::vector<K::Point_3>& contour_vertices,
                                    const std::vector<std::size_t>& contour_ring_ends) {
  const ExactMesh em =
      conform_exact(regions, planes, threads, progress, keep_planes, contour_vertices, contour_ring_ends);
  RoundingReport local;
  return round_exact_mesh(em, report ? *report : local, threads);
}

}  // namespace xsect::core::internal
