// Conforming, welded, triangulated interface mesh (internal/conform_mesh.h).
#include <CGAL/Constrained_Delaunay_triangulation_2.h>
#include <CGAL/Triangulation_face_base_with_info_2.h>
#include <CGAL/Triangulation_vertex_base_with_info_2.h>
#include <gmpxx.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <deque>
#include <map>
#include <optional>
#include <set>
#include <tuple>

#include "internal/conform_mesh.h"
#include "internal/diagram_parallel.h"
#include "xsect/common/errors.h"

namespace xsect::core::internal {
namespace {

using Vb = CGAL::Triangulation_vertex_base_with_info_2<int, K>;
using Fbi = CGAL::Triangulation_face_base_with_info_2<int, K>;
using Fb = CGAL::Constrained_triangulation_face_base_2<K, Fbi>;
using Tds = CGAL::Triangulation_data_structure_2<Vb, Fb>;
using Cdt = CGAL::Constrained_Delaunay_triangulation_2<K, Tds, CGAL::Exact_predicates_tag>;

/// Projection of a plane onto the coordinate plane of its dominant normal axis: a bijection
/// of the plane, exact. `ccw`: projected counter-clockwise = counter-clockwise around the
/// plane's normal.
struct Projection {
  int drop = 2;
  bool ccw = true;
  explicit Projection(const K::Plane_3& pl) {
    const FT n[3] = {pl.a(), pl.b(), pl.c()};
    drop = 0;
    for (int ax = 1; ax < 3; ++ax)
      if (CGAL::compare(CGAL::abs(n[ax]), CGAL::abs(n[drop])) == CGAL::LARGER) drop = ax;
    ccw = CGAL::is_positive(n[drop]);
  }
  /// Exact projected coordinates of `p` (evaluates `p` exactly; cached in its lazy rep).
  std::array<K::Exact_kernel::FT, 2> exact(const K::Point_3& p) const {
    const K::Exact_kernel::Point_3& e = CGAL::exact(p);
    if (drop == 0) return {e.y(), e.z()};
    if (drop == 1) return {e.z(), e.x()};
    return {e.x(), e.y()};
  }
  /// The projected point as a lazy leaf holding its exact value: exact fallbacks of later
  /// predicates (the CDT's) then have no expression DAG to walk.
  K::Point_2 leaf(const K::Point_3& p) const {
    const auto c = exact(p);
    return K::Point_2::Rep(K::Exact_kernel::Point_2(c[0], c[1]));
  }
};

/// An end point of an edge on a line: the coverage changes by `d` from parameter `*t` on
/// (`t` points into the exact value of the vertex, cached in its lazy rep: no copy).
struct LineEvent {
  const K::Exact_kernel::FT* t;
  int d;
  const K::Point_3* p;
};

/// Sorts `ev` by parameter and calls `f(coverage before, coverage after, point)` once per
/// distinct parameter (the summed change of all events there); returns the final coverage.
template <class F>
int sweep_line(std::vector<LineEvent>& ev, F&& f) {
  std::sort(ev.begin(), ev.end(), [](const LineEvent& x, const LineEvent& y) { return *x.t < *y.t; });
  int cov = 0;
  for (std::size_t i = 0; i < ev.size();) {
    std::size_t j = i;
    int delta = 0;
    while (j < ev.size() && *ev[j].t == *ev[i].t) delta += ev[j++].d;
    f(cov, cov + delta, ev[i].p);
    cov += delta;
    i = j;
  }
  return cov;
}

/// Coordinate `axis` (0..2) of the exact value of `p` (a reference into its lazy rep).
const K::Exact_kernel::FT& exact_coordinate(const K::Point_3& p, int axis) {
  const auto& e = CGAL::exact(p).rep();
  return axis == 0 ? e.x() : axis == 1 ? e.y() : e.z();
}

/// The boundary of the union of a group's convex regions (same oriented plane, same labels):
/// every region edge adds its direction (+1/-1 along its line) to the elementary intervals
/// it covers; edges shared by two regions of the group cancel (also across T-junctions).
/// Maximal runs of equal nonzero coverage are returned as segments (their interior
/// vertices dropped: the T-junction pass re-inserts those other surfaces need).
std::vector<std::pair<K::Point_3, K::Point_3>> union_boundary(
    const std::vector<const InterfaceRegion*>& group, const Projection& pr,
    const std::vector<const K::Plane_3*>& keep_planes,
    std::vector<std::pair<K::Point_3, K::Point_3>>* kept) {
  // All keys and parameters are computed on the exact values of the vertices (mpq), not as
  // lazy expressions: equal lines and equal parameters are the rule here, and comparing
  // equal lazy values forces exact evaluation of every node of their expression DAGs.
  using EFT = K::Exact_kernel::FT;
  using Event = LineEvent;
  std::map<std::array<EFT, 3>, std::vector<Event>> lines;  // lexicographic on exact rationals
  std::map<std::array<EFT, 3>, std::vector<Event>> kept_lines;
  // The line of an edge, and whether it is a kept contour edge, depend only on the plane
  // its edge lies on (InterfaceRegion::edge; all regions of the group are on one plane):
  // computed (rational line key, exact has_on tests) once per such plane, not per edge.
  struct Line {
    std::vector<Event>* ev;
    std::vector<Event>* kept;  ///< null: not on a keep plane
    int axis;                  ///< the 3D coordinate that parametrises the line
  };
  std::map<int, Line> by_plane;
  // Projected coordinates (pr.exact: [0], [1]) are these 3D axes.
  const int proj_axis[3][2] = {{1, 2}, {2, 0}, {0, 1}};
  for (const InterfaceRegion* r : group) {
    const std::size_t n = r->loop.size();
    const bool with_planes = r->edge.size() == n;
    for (std::size_t k = 0; k < n; ++k) {
      const K::Point_3 &P3 = r->loop[k], &Q3 = r->loop[(k + 1) % n];
      const auto known = with_planes ? by_plane.find(r->edge[k]) : by_plane.end();
      Line fresh{nullptr, nullptr, 0};
      const Line* line = known != by_plane.end() ? &known->second : nullptr;
      if (!line) {
        bool keep = false;
        for (const K::Plane_3* q : keep_planes) keep = keep || (q->has_on(P3) && q->has_on(Q3));
        const std::array<EFT, 2> P = pr.exact(P3), Q = pr.exact(Q3);
        // Line a x + b y + c = 0 through P, Q, canonical (first nonzero of a, b equal to 1).
        EFT a = P[1] - Q[1], b = Q[0] - P[0];
        const bool use_y = !CGAL::is_zero(a);  // not horizontal: parametrise by y
        const EFT sc = use_y ? a : b;
        a /= sc;
        b /= sc;
        EFT c = -(a * P[0] + b * P[1]);
        fresh.axis = proj_axis[pr.drop][use_y ? 1 : 0];
        if (keep) fresh.kept = &kept_lines[{a, b, c}];
        fresh.ev = &lines[{std::move(a), std::move(b), std::move(c)}];
        line = with_planes ? &by_plane.emplace(r->edge[k], fresh).first->second : &fresh;
      }
      const EFT &tp = exact_coordinate(P3, line->axis), &tq = exact_coordinate(Q3, line->axis);
      const int dir = tp < tq ? 1 : -1;
      if (line->kept) {
        // Kept contour edges: covered or not, whatever the direction (both sides of the
        // section plane contribute the same edge, in opposite directions).
        line->kept->push_back({dir > 0 ? &tp : &tq, +1, dir > 0 ? &P3 : &Q3});
        line->kept->push_back({dir > 0 ? &tq : &tp, -1, dir > 0 ? &Q3 : &P3});
      }
      if (dir > 0) {
        line->ev->push_back({&tp, +1, &P3});
        line->ev->push_back({&tq, -1, &Q3});
      } else {
        line->ev->push_back({&tq, -1, &Q3});
        line->ev->push_back({&tp, +1, &P3});
      }
    }
  }
  std::vector<std::pair<K::Point_3, K::Point_3>> out;
  for (auto& [key, ev] : lines) {
    // Coverage at an elementary interval: sum over edges covering it of their direction.
    // Events of an edge: it covers [min, max]; direction +1 contributes at min (+1) and max
    // (-1); direction -1 contributes -1 at min and +1 at max (so the summed change at a
    // parameter is the coverage change there).
    int run = 0;
    const K::Point_3* run_start = nullptr;
    const int cov = sweep_line(ev, [&](int, int next, const K::Point_3* p) {
      if (next == run) return;
      if (run != 0) out.emplace_back(run > 0 ? *run_start : *p, run > 0 ? *p : *run_start);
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
  for (auto& [key, ev] : kept_lines) {
    const K::Point_3* start = nullptr;
    sweep_line(ev, [&](int before, int after, const K::Point_3* p) {
      if (before == 0 && after > 0) start = p;
      if (before > 0 && after == 0) kept->emplace_back(*start, *p);
    });
  }
  return out;
}

/// A point in homogeneous integer coordinates (x, y, z) / w, w > 0 (common denominator of
/// its exact rational coordinates). Collinearity and order along a line are then decided
/// by integer cross-multiplication: no rational arithmetic (and no gcd) per test, which the
/// exact fallbacks of CGAL's collinear / distance predicates on mpq points would cost --
/// and the T-junction candidates that do lie on a segment always need the exact test.
struct Homogeneous {
  mpz_class c[3], w;
  explicit Homogeneous(const K::Exact_kernel::Point_3& e) {
    const K::Exact_kernel::FT* q[3] = {&e.rep().x(), &e.rep().y(), &e.rep().z()};
    w = 1;
    for (const auto* x : q) mpz_lcm(w.get_mpz_t(), w.get_mpz_t(), x->get_den_mpz_t());
    for (int i = 0; i < 3; ++i) c[i] = q[i]->get_num() * (w / q[i]->get_den());
  }
};

/// Exact: p strictly inside the segment (a, b), a != b. `ia` are the interval
/// approximations of the three points (a quick exact rejection when the cross product
/// (b - a) x (p - a) is certainly nonzero).
bool strictly_inside_segment(const Homogeneous& a, const Homogeneous& b, const Homogeneous& p,
                             const std::array<const K::Point_3*, 3>& pts) {
  {
    CGAL::Protect_FPU_rounding<true> guard;
    using IA = CGAL::Interval_nt<false>;
    const auto &A = CGAL::approx(*pts[0]), &B = CGAL::approx(*pts[1]), &P = CGAL::approx(*pts[2]);
    const IA u[3] = {B.x() - A.x(), B.y() - A.y(), B.z() - A.z()};
    const IA v[3] = {P.x() - A.x(), P.y() - A.y(), P.z() - A.z()};
    for (int i = 0; i < 3; ++i) {
      const IA c = u[(i + 1) % 3] * v[(i + 2) % 3] - u[(i + 2) % 3] * v[(i + 1) % 3];
      if (c.inf() > 0 || c.sup() < 0) return false;
    }
  }
  // u = (b - a) * wa * wb, v = (p - a) * wa * wp: same directions, positive factors.
  mpz_class u[3], v[3];
  for (int i = 0; i < 3; ++i) {
    u[i] = b.c[i] * a.w - a.c[i] * b.w;
    v[i] = p.c[i] * a.w - a.c[i] * p.w;
  }
  for (int i = 0; i < 3; ++i)
    if (u[(i + 1) % 3] * v[(i + 2) % 3] != u[(i + 2) % 3] * v[(i + 1) % 3]) return false;
  // Collinear: p = a + t (b - a) with t = (v_i / (wa wp)) / (u_i / (wa wb)) on an axis
  // where u_i != 0; strictly inside iff 0 < t < 1, i.e. v_i wb has u_i's sign and
  // |v_i wb| < |u_i wp|.
  int ax = 0;
  while (ax < 3 && sgn(u[ax]) == 0) ++ax;
  XSECT_CHECK(ax < 3, "degenerate boundary segment");
  const mpz_class vt = v[ax] * b.w, ut = u[ax] * p.w;
  if (sgn(vt) != sgn(ut)) return false;
  return sgn(ut) > 0 ? vt < ut : vt > ut;
}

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
                        const std::vector<K::Point_3>& contour_vertices) {
  // 1. Groups: same oriented plane, same (front, back) labels.
  std::map<std::tuple<int, bool, std::int32_t, std::int32_t>, std::vector<const InterfaceRegion*>> by_key;
  for (const auto& r : regions) by_key[{r.plane.id, r.plane.flip, r.front, r.back}].push_back(&r);
  std::vector<std::vector<const InterfaceRegion*>> groups;
  groups.reserve(by_key.size());
  for (auto& [k, g] : by_key) groups.push_back(std::move(g));
  by_key.clear();

  // 2. Boundary of each group's union (internal fragment edges cancel).
  std::vector<std::vector<std::pair<K::Point_3, K::Point_3>>> bnd(groups.size()), kept(groups.size());
  parallel_for(groups.size(), threads, [&](std::size_t gi) {
    const Projection pr(planes.oriented(groups[gi][0]->plane));
    const std::size_t id = std::size_t(groups[gi][0]->plane.id);
    std::vector<const K::Plane_3*> keep;
    if (id < keep_planes.size())
      for (const K::Plane_3* q : keep_planes[id])
        // A group on the section plane itself keeps nothing extra (its edges are all on it).
        if (!(CGAL::parallel(*q, planes.canonical(int(id))) && q->has_on(groups[gi][0]->loop[0])))
          keep.push_back(q);
    bnd[gi] = union_boundary(groups[gi], pr, keep, &kept[gi]);
  });
  progress("conform", 0.2);

  // 3. Weld the segment end points on exact coordinates.
  std::map<K::Point_3, int, K::Less_xyz_3> index;
  std::vector<K::Point_3> pts;
  std::vector<std::vector<std::pair<int, int>>> segs(groups.size());
  std::vector<std::size_t> n_boundary(groups.size());  // segs[gi][0 .. n) are boundary
  for (std::size_t gi = 0; gi < groups.size(); ++gi) {
    n_boundary[gi] = bnd[gi].size();
    bnd[gi].insert(bnd[gi].end(), kept[gi].begin(), kept[gi].end());
  }
  kept.clear();
  for (std::size_t gi = 0; gi < groups.size(); ++gi)
    for (const auto& [a, b] : bnd[gi]) {
      int ids[2];
      const K::Point_3* ab[2] = {&a, &b};
      for (int e = 0; e < 2; ++e) {
        auto [it, fresh] = index.emplace(*ab[e], static_cast<int>(pts.size()));
        if (fresh) pts.push_back(*ab[e]);
        ids[e] = it->second;
      }
      segs[gi].emplace_back(ids[0], ids[1]);
    }
  // Input contour vertices that are not segment end points (inside a straight run of a
  // contour): candidates for the T-junction pass below, ids npts + k; only those that lie
  // strictly inside some segment become mesh points.
  const std::size_t npts = pts.size();
  std::vector<K::Point_3> extra;
  std::vector<char> is_contour(npts, 0);  // welded points that are input contour vertices
  for (const K::Point_3& p : contour_vertices) {
    const auto [it, fresh] = index.emplace(p, static_cast<int>(npts + extra.size()));
    if (fresh)
      extra.push_back(p);
    else if (std::size_t(it->second) < npts)
      is_contour[std::size_t(it->second)] = 1;
  }
  index.clear();
  bnd.clear();
  if (pts.empty()) {
    progress("conform", 1.0);
    return {};
  }

  // 4. T-junctions: welded points (and input contour vertices) strictly inside a segment
  //    split it.
  auto point = [&](int id) -> const K::Point_3& {
    return std::size_t(id) < npts ? pts[std::size_t(id)] : extra[std::size_t(id) - npts];
  };
  const std::size_t ncand = npts + extra.size();
  std::vector<std::array<double, 3>> approx(ncand);
  double lo[3] = {HUGE_VAL, HUGE_VAL, HUGE_VAL}, hi[3] = {-HUGE_VAL, -HUGE_VAL, -HUGE_VAL};
  for (std::size_t i = 0; i < ncand; ++i) {
    const K::Point_3& p = point(int(i));
    approx[i] = {CGAL::to_double(p.x()), CGAL::to_double(p.y()), CGAL::to_double(p.z())};
    if (i >= npts) continue;  // the grid spans the segments; farther candidates clamp to it
    for (int a = 0; a < 3; ++a) {
      lo[a] = std::min(lo[a], approx[i][a]);
      hi[a] = std::max(hi[a], approx[i][a]);
    }
  }
  Grid g;
  const int per_axis = std::clamp(static_cast<int>(std::cbrt(double(pts.size()))), 1, 128);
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
  std::vector<std::optional<Homogeneous>> hom(ncand);
  parallel_for(ncand, threads, [&](std::size_t i) { hom[i].emplace(CGAL::exact(point(int(i)))); });
  std::vector<std::vector<std::vector<int>>> chains(groups.size());
  parallel_for(groups.size(), threads, [&](std::size_t gi) {
    for (const auto& [a, b] : segs[gi]) {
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
              if (strictly_inside_segment(*hom[std::size_t(a)], *hom[std::size_t(b)], *hom[std::size_t(p)],
                                          {&pts[a], &pts[b], &point(p)}))
                on.push_back(p);
            }
      if (on.size() > 1) {
        // Order along a -> b: on an axis where b differs from a, by the coordinate times
        // the direction's sign (integer cross-multiplication; the points are distinct).
        const Homogeneous &A = *hom[std::size_t(a)], &B = *hom[std::size_t(b)];
        int ax = 0, dir = 0;
        for (; ax < 3; ++ax)
          if ((dir = sgn(B.c[ax] * A.w - A.c[ax] * B.w)) != 0) break;
        std::sort(on.begin(), on.end(), [&](int p, int q) {
          const Homogeneous &P = *hom[std::size_t(p)], &Q = *hom[std::size_t(q)];
          const int c = sgn(P.c[ax] * Q.w - Q.c[ax] * P.w);
          return dir > 0 ? c < 0 : c > 0;
        });
      }
      std::vector<int> ch{a};
      ch.insert(ch.end(), on.begin(), on.end());
      ch.push_back(b);
      chains[gi].push_back(std::move(ch));
    }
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
        id[k] = static_cast<int>(pts.size());
        pts.push_back(extra[k]);
        is_contour.push_back(1);
      }
    for (auto& cs : chains)
      for (auto& ch : cs)
        for (int& p : ch)
          if (std::size_t(p) >= npts) p = id[std::size_t(p) - npts];
    extra.clear();
  }
  progress("conform", 0.4);

  // 5. Constrained Delaunay triangulation of each group's polygons with holes; inside =
  //    odd nesting level (flood fill from the infinite face across constrained edges).
  std::vector<std::vector<meshing::Tri>> tris(groups.size());
  parallel_for(groups.size(), threads, [&](std::size_t gi) {
    const Projection pr(planes.oriented(groups[gi][0]->plane));
    Cdt cdt;
    std::map<int, Cdt::Vertex_handle> vh;
    auto vertex = [&](int id) {
      auto it = vh.find(id);
      if (it != vh.end()) return it->second;
      Cdt::Vertex_handle v = cdt.insert(pr.leaf(pts[std::size_t(id)]));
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
  em.points = std::move(pts);
  em.contour = std::move(is_contour);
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
                                    const std::vector<K::Point_3>& contour_vertices) {
  const ExactMesh em = conform_exact(regions, planes, threads, progress, keep_planes, contour_vertices);
  RoundingReport local;
  return round_exact_mesh(em, report ? *report : local);
}

}  // namespace xsect::core::internal
