// xsect::fairing (fair.h): classification of vertices, edge splitting ('full') and
// guarded Taubin smoothing of the non-manifold interface mesh. No CGAL here (internal.h).
#include "xsect/fairing/fair.h"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <limits>
#include <map>
#include <numeric>
#include <optional>

#include "internal.h"
#include "xsect/meshing/contour_tolerance.h"
#include "xsect/meshing/parallel.h"
#include "xsect/meshing/soup_defects.h"
#include "xsect/meshing/winding.h"
#include "xsect/common/errors.h"

namespace xsect::fairing {
namespace {

using meshing::InterfaceMesh;
using meshing::Tri;
using detail::EdgeUse;
using detail::edge_uses;
using detail::for_each_edge;
/// The guard compares vertex indices (a vertex moved onto another is still two vertices, and
/// the triangles through them must not touch), as before the guard shared the validator's
/// predicate.
constexpr meshing::VertexIdentity kIdentity = meshing::VertexIdentity::index;

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

Box3 box_for(const InterfaceMesh& m, const sections::SectionSet& s) {
  if (s.box) return *s.box;
  Box3 b{m.vertices.empty() ? Point3{} : m.vertices[0], m.vertices.empty() ? Point3{} : m.vertices[0]};
  for (const auto& p : m.vertices) {
    b.min = {std::min(b.min.x, p.x), std::min(b.min.y, p.y), std::min(b.min.z, p.z)};
    b.max = {std::max(b.max.x, p.x), std::max(b.max.y, p.y), std::max(b.max.z, p.z)};
  }
  return b;
}

std::uint8_t box_bits(const Point3& p, const Box3& b) {
  std::uint8_t bits = 0;
  if (p.x == b.min.x) bits |= 1;
  if (p.x == b.max.x) bits |= 2;
  if (p.y == b.min.y) bits |= 4;
  if (p.y == b.max.y) bits |= 8;
  if (p.z == b.min.z) bits |= 16;
  if (p.z == b.max.z) bits |= 32;
  return bits;
}

/// The distance within which eval::validate_interface_mesh takes a mesh vertex for a contour
/// vertex (docs/output.md: 1e-9 of the diagonal of all mesh and contour points). The core's
/// double vertices are not always within 1 ulp of their section plane (measured: contour
/// vertices of the oblique phantom 1.06 ulp-boxes off it), so the 1-ulp box alone frees
/// vertices the validator holds to a contour. Fixing every vertex
/// within this distance of a known region only fixes more (never frees one on it).
double interpolation_slack(const InterfaceMesh& m, const sections::SectionSet& s) {
  const std::optional<double> diag = meshing::contour_bbox_diagonal(m, s);
  return diag ? meshing::kContourMatchRelative * *diag : 0;
}

/// Classification with the junction-curve neighbours the smoother needs.
struct Classified {
  std::vector<VertexConstraint> c;
  std::vector<std::array<std::int32_t, 2>> curve_nb;  ///< for on_curve vertices
};

Classified classify(const InterfaceMesh& m, const sections::SectionSet& s) {
  const std::size_t V = m.vertices.size();
  Classified out;
  out.c.resize(V);
  out.curve_nb.assign(V, {-1, -1});
  const Box3 box = box_for(m, s);
  for (std::size_t i = 0; i < V; ++i) out.c[i].box_faces = box_bits(m.vertices[i], box);
  const std::vector<char> on = detail::on_known_regions(m.vertices, s, interpolation_slack(m, s));
  for (std::size_t i = 0; i < V; ++i) out.c[i].on_section = on[i];

  // Box face of a triangle: faces shared by its three vertices.
  auto tri_box = [&](std::int32_t t) {
    const Tri& q = m.triangles[t];
    return static_cast<std::uint8_t>(out.c[q[0]].box_faces & out.c[q[1]].box_faces &
                                     out.c[q[2]].box_faces);
  };
  auto pair_of = [&](std::int32_t t) {
    return std::make_pair(std::min(m.label_front[t], m.label_back[t]),
                          std::max(m.label_front[t], m.label_back[t]));
  };
  std::vector<int> degree(V, 0);
  const std::vector<EdgeUse> e = edge_uses(m.triangles);
  for_each_edge(e, [&](std::size_t b, std::size_t en) {
    bool feature = en - b != 2;
    if (!feature)
      feature = pair_of(e[b].tri) != pair_of(e[b + 1].tri) || tri_box(e[b].tri) != tri_box(e[b + 1].tri);
    if (!feature) return;
    for (std::int32_t v : {e[b].lo, e[b].hi}) {
      const std::int32_t w = v == e[b].lo ? e[b].hi : e[b].lo;
      if (degree[v] < 2) out.curve_nb[v][degree[v]] = w;
      ++degree[v];
    }
  });
  for (std::size_t i = 0; i < V; ++i) {
    out.c[i].on_curve = degree[i] == 2;
    out.c[i].corner = degree[i] == 1 || degree[i] > 2;
  }
  return out;
}

struct NearestPoint {
  Point3 p;
  double dist = std::numeric_limits<double>::infinity();
};

/// The nearest of `pts` to every query point (dist infinity if none): `pts` sorted by x, each
/// query scans outward in x until |dx| exceeds the best distance found.
std::vector<NearestPoint> nearest_points(const std::vector<Point3>& q, std::vector<Point3> pts) {
  std::vector<NearestPoint> out(q.size());
  std::sort(pts.begin(), pts.end(), [](const Point3& a, const Point3& b) { return a.x < b.x; });
  for (std::size_t i = 0; i < q.size(); ++i) {
    const Point3& p = q[i];
    const auto mid = std::lower_bound(pts.begin(), pts.end(), p.x,
                                      [](const Point3& a, double x) { return a.x < x; }) - pts.begin();
    double best2 = std::numeric_limits<double>::infinity();
    std::ptrdiff_t arg = -1;
    auto try_point = [&](std::ptrdiff_t k) {
      const Point3 d = pts[k] - p;
      if (dot(d, d) < best2) { best2 = dot(d, d); arg = k; }
    };
    for (std::ptrdiff_t k = mid; k < static_cast<std::ptrdiff_t>(pts.size()); ++k) {
      const double dx = pts[k].x - p.x;
      if (dx * dx > best2) break;
      try_point(k);
    }
    for (std::ptrdiff_t k = mid - 1; k >= 0; --k) {
      const double dx = p.x - pts[k].x;
      if (dx * dx > best2) break;
      try_point(k);
    }
    if (arg >= 0) out[i] = {pts[arg], std::sqrt(best2)};
  }
  return out;
}

/// Neighbours of every vertex (CSR), unique.
void vertex_neighbours(std::size_t V, const std::vector<Tri>& t, std::vector<std::int32_t>& start,
                       std::vector<std::int32_t>& nb) {
  std::vector<std::pair<std::int32_t, std::int32_t>> pairs;
  pairs.reserve(6 * t.size());
  for (const Tri& q : t)
    for (int k = 0; k < 3; ++k) {
      pairs.emplace_back(q[k], q[(k + 1) % 3]);
      pairs.emplace_back(q[(k + 1) % 3], q[k]);
    }
  std::sort(pairs.begin(), pairs.end());
  pairs.erase(std::unique(pairs.begin(), pairs.end()), pairs.end());
  start.assign(V + 1, 0);
  for (const auto& p : pairs) ++start[p.first + 1];
  for (std::size_t i = 0; i < V; ++i) start[i + 1] += start[i];
  nb.resize(pairs.size());
  for (std::size_t i = 0; i < pairs.size(); ++i) nb[i] = pairs[i].second;
}

/// Splits long edges (fair.h, FairOptions::split_long_edges). Each pass splits, longest first, edges none
/// of whose triangles is touched by another split of the pass. Returns the edges split.
std::size_t split_long_edges(InterfaceMesh& m, const sections::SectionSet& s, const FairOptions& opt) {
  std::size_t total = 0;
  double thr2 = -1;  // from the input's median edge length, fixed over the passes
  for (int pass = 0; pass < opt.split_passes; ++pass) {
    const Classified cl = classify(m, s);
    const std::vector<EdgeUse> e = edge_uses(m.triangles);
    struct Cand { double len2; std::size_t b, en; };
    std::vector<Cand> cands;
    std::vector<double> lens;
    for_each_edge(e, [&](std::size_t b, std::size_t en) {
      const Point3 d = m.vertices[e[b].hi] - m.vertices[e[b].lo];
      lens.push_back(dot(d, d));
      cands.push_back({dot(d, d), b, en});
    });
    if (lens.empty()) break;
    if (thr2 < 0) {
      std::nth_element(lens.begin(), lens.begin() + lens.size() / 2, lens.end());
      thr2 = lens[lens.size() / 2] * opt.split_factor * opt.split_factor;
    }
    std::sort(cands.begin(), cands.end(), [](const Cand& a, const Cand& b) { return a.len2 > b.len2; });
    std::vector<char> used(m.triangles.size(), 0);
    InterfaceMesh next = m;
    std::vector<std::int32_t> created;
    std::size_t splits = 0;
    for (const Cand& c : cands) {
      if (c.len2 <= thr2) break;
      const std::int32_t a = e[c.b].lo, b = e[c.b].hi;
      if (cl.c[a].fixed() && cl.c[b].fixed()) continue;
      bool free = true;
      for (std::size_t k = c.b; k < c.en; ++k) free = free && !used[e[k].tri];
      if (!free) continue;
      const Point3& pa = m.vertices[a];
      const Point3& pb = m.vertices[b];
      const auto mid = static_cast<std::int32_t>(next.vertices.size());
      next.vertices.push_back({(pa.x + pb.x) / 2, (pa.y + pb.y) / 2, (pa.z + pb.z) / 2});
      for (std::size_t k = c.b; k < c.en; ++k) {
        const std::int32_t t = e[k].tri;
        used[t] = 1;
        const Tri q = m.triangles[t];
        int i = 0;  // q[i] -> q[i+1] is the edge (either direction)
        while (!((q[i] == a || q[i] == b) && (q[(i + 1) % 3] == a || q[(i + 1) % 3] == b))) ++i;
        const std::int32_t x = q[i], y = q[(i + 1) % 3], z = q[(i + 2) % 3];
        next.triangles[t] = {x, mid, z};
        next.triangles.push_back({mid, y, z});
        next.label_front.push_back(m.label_front[t]);
        next.label_back.push_back(m.label_back[t]);
        if (!m.owner.empty()) next.owner.push_back(m.owner[t]);
        created.push_back(t);
        created.push_back(static_cast<std::int32_t>(next.triangles.size() - 1));
      }
      ++splits;
    }
    if (splits == 0) break;
    // The rounded midpoints are off their edges by < 1 ulp; keep the pass only if that
    // broke nothing (exactly checked).
    if (!meshing::find_soup_defects_of(next.vertices, next.triangles, created, kIdentity).empty()) break;
    m = std::move(next);
    total += splits;
  }
  return total;
}

/// Distance from p to the known region of section `sec` (its plane when the whole plane is
/// known); `inside_out` (optional) receives whether p projects into the known region.
/// Doubles: a step bound, not a decision.
double known_region_distance(const Point3& p, const sections::Section& sec, bool* inside_out = nullptr) {
  const Vector3 n = sec.normal();
  const double len = norm(n);
  if (inside_out) *inside_out = !sec.known;
  if (len == 0) return std::numeric_limits<double>::infinity();
  const double perp = std::abs(dot(p - sec.origin, n)) / len;
  if (!sec.known) return perp;
  const Point2 q = sec.to_plane(p);
  bool inside = false;  // even-odd over all rings (outer rings and holes)
  double d2 = std::numeric_limits<double>::infinity();
  auto ring = [&](const Ring2& r) {
    for (std::size_t i = 0, m = r.size(); i < m; ++i) {
      const Point2 &a = r[i], &b = r[(i + 1) % m];
      if ((a.y > q.y) != (b.y > q.y) && q.x < a.x + (q.y - a.y) * (b.x - a.x) / (b.y - a.y)) inside = !inside;
      const double ex = b.x - a.x, ey = b.y - a.y, l2 = ex * ex + ey * ey;
      const double t = l2 > 0 ? std::clamp(((q.x - a.x) * ex + (q.y - a.y) * ey) / l2, 0.0, 1.0) : 0.0;
      const double dx = a.x + t * ex - q.x, dy = a.y + t * ey - q.y;
      d2 = std::min(d2, dx * dx + dy * dy);
    }
  };
  for (const auto& poly : *sec.known) {
    ring(poly.outer);
    for (const auto& h : poly.holes) ring(h);
  }
  if (inside_out) *inside_out = inside;
  return inside ? perp : std::sqrt(perp * perp + d2);
}

/// Is the cap vertex p (beyond its interface's nearest contour vertex qa, on section ka)
/// closed off by data: does the ray from qa through p meet, beyond p and within
/// `reach` × |p − qa| of qa, the known region of another section? Then the label's end lies
/// between two sections that both see it (one shows the contour, the other where it is not),
/// and the exact partition's flat cap halfway between them may be rounded. An open cap
/// (toward the box, or toward no data) is left nearly where it is. Doubles: a step bound.
bool cap_closed(const Point3& qa, const Point3& p, std::size_t ka, const sections::SectionSet& s, double reach) {
  const Point3 w = p - qa;
  for (std::size_t k = 0; k < s.sections.size(); ++k) {
    if (k == ka) continue;
    const sections::Section& sec = s.sections[k];
    const Vector3 n = sec.normal();
    const double den = dot(w, n);
    if (den == 0) continue;
    const double t = dot(sec.origin - qa, n) / den;
    if (!(t > 1 && t <= reach)) continue;
    bool inside = false;  // the ray's point on the plane projects into the known region
    known_region_distance(qa + t * w, sec, &inside);
    if (inside) return true;
  }
  return false;
}

/// Widens [lo, hi] by the range of x·n over the part of section `sec`'s plane inside `box`
/// (unchanged when the plane misses the box). A linear function on the convex polygon
/// plane ∩ box takes its extremes at the polygon's corners, which lie on the box's edges.
/// Doubles: a step bound, not a decision.
void widen_by_plane_extent(const sections::Section& sec, const Box3& box, const Vector3& n, double& lo, double& hi) {
  const Vector3 sn = sec.normal();
  auto corner = [&](int k) {
    return Point3{(k & 1) ? box.max.x : box.min.x, (k & 2) ? box.max.y : box.min.y, (k & 4) ? box.max.z : box.min.z};
  };
  auto take = [&](const Point3& x) {
    lo = std::min(lo, dot(x, n));
    hi = std::max(hi, dot(x, n));
  };
  for (int a = 0; a < 8; ++a)
    for (int bit = 1; bit < 8; bit <<= 1) {
      if (a & bit) continue;  // each of the 12 edges once, from its corner with the bit clear
      const Point3 u = corner(a), w = corner(a | bit);
      const double du = dot(u - sec.origin, sn), dw = dot(w - sec.origin, sn);
      if (du == 0) take(u);
      if (dw == 0) take(w);
      if ((du < 0 && dw > 0) || (du > 0 && dw < 0)) take(u + (du / (du - dw)) * (w - u));
    }
}

/// Distance from p to the nearest known region of any section.
double known_distance(const Point3& p, const sections::SectionSet& s) {
  double dmin = std::numeric_limits<double>::infinity();
  for (const auto& sec : s.sections) dmin = std::min(dmin, known_region_distance(p, sec));
  return dmin;
}

/// Parts and pieces of the surfaces (combinatorial, vertex indices only; O(L · T + T log T)).
/// A *part* is an edge-connected component of one label's closed surface (the validator's
/// components), numbered over all labels; `front`/`back`: the part of each triangle's two
/// sides. A *piece*: the triangles with the same label pair {a, b} whose sides lie on the
/// same two parts, numbered 0, 1, ... in order of first triangle.
struct SurfacePieces {
  std::vector<std::int32_t> front, back, piece;
  std::size_t parts = 0;
};
SurfacePieces surface_pieces(const InterfaceMesh& m) {
  const std::size_t T = m.triangles.size();
  SurfacePieces sp;
  std::vector<std::int32_t>& front = sp.front;
  std::vector<std::int32_t>& back = sp.back;
  front.assign(T, -1);
  back.assign(T, -1);
  for (const meshing::Label l : meshing::labels_in(m)) {
    const detail::LabelParts lp = detail::label_parts(m, l);
    const auto first = static_cast<std::int32_t>(sp.parts);
    for (std::size_t i = 0; i < lp.index.size(); ++i) {
      const std::int32_t t = lp.index[i];
      if (m.label_front[t] == l) front[t] = first + lp.parts.of[i];
      if (m.label_back[t] == l) back[t] = first + lp.parts.of[i];
    }
    sp.parts += lp.parts.count;
  }
  std::map<std::array<std::int64_t, 4>, std::int32_t> id;
  std::vector<std::int32_t>& piece = sp.piece;
  piece.resize(T);
  for (std::size_t t = 0; t < T; ++t) {
    const bool swap = m.label_front[t] > m.label_back[t];
    const std::array<std::int64_t, 4> key{swap ? m.label_back[t] : m.label_front[t], swap ? back[t] : front[t],
                                          swap ? m.label_front[t] : m.label_back[t], swap ? front[t] : back[t]};
    piece[t] = id.emplace(key, static_cast<std::int32_t>(id.size())).first->second;
  }
  return sp;
}

/// A vertex's allowed region: the closed ball (centre, radius); radius -1 = unbounded. The
/// start position is always inside (the centre for the default ball, on the sphere for the
/// toward-interpolant ball).
struct MoveBall {
  Point3 centre;
  double radius = -1;
};

/// The displacement bound of every free vertex (FairOptions::max_move_fraction; radius -1 =
/// unbounded; fixed vertices are not set). `tstart`/`tv`: triangles around each vertex (CSR).
/// Between two sections that see its interface, a vertex p may move
///   max_move_fraction × dist(p, [qa, qb]) + curvature_allowance × |qa − qb|,
/// qa = the nearest contour vertex of p's surface piece (its label pair on the same two
/// components of the labels' surfaces: surface_pieces), qb = the nearest one on another
/// section: the exact partition's deviation from the straight interpolation of the
/// two contours (staircase, spike) is what smoothing may remove; a wall already straight
/// between its contours (a prism) stays. Beyond the contours (p not between qa and qb along
/// qa→qb: a cap toward the box or an empty section), beyond every section's plane (outside
/// the range the planes cover inside the box along their principal normal), or on a
/// piece seen by at most one section, p may move cap_move_fraction × its distance to
/// the nearest known region.
/// Doubles only: this bounds step lengths; validity stays the exact guard's decision.
/// Cost: O(V·(S + known-region edges)) distances + per (pair, section) an x-sorted nearest-point
/// sweep (+ O(S) ray tests per cap vertex with closed_cap_fraction). Options that reshape the
/// ball: toward_interpolant (the ball on [p, c], c = the interpolation point), closed_cap_fraction.
std::vector<MoveBall> move_balls(const InterfaceMesh& m, const sections::SectionSet& s, const Classified& cl,
                                 const std::vector<std::int32_t>& tstart, const std::vector<std::int32_t>& tv,
                                 const FairOptions& opt) {
  const std::size_t V = m.vertices.size(), S = s.sections.size();
  std::vector<MoveBall> radius(V);
  for (std::size_t i = 0; i < V; ++i) radius[i].centre = m.vertices[i];
  if (opt.max_move_fraction <= 0 || S == 0) return radius;
  auto known_dist = [&](const Point3& p) { return known_distance(p, s); };
  // The range [slo, shi] the section planes cover inside the box along their principal
  // normal: a vertex outside it is beyond every section, a cap whichever two contour vertices
  // are nearest (a sweep of nearly coplanar frames: the nearest two may lie on two frames µm
  // apart, ~50 mm away, with the vertex's projection between them; docs/fairing.md).
  const std::optional<Vector3> pn = detail::principal_section_normal(s);
  double slo = std::numeric_limits<double>::infinity(), shi = -slo;
  if (pn) {
    const Box3 box = box_for(m, s);
    for (const auto& sec : s.sections) widen_by_plane_extent(sec, box, *pn, slo, shi);
  }
  auto beyond_every_section = [&](const Point3& p) {
    return pn && (dot(p, *pn) < slo || dot(p, *pn) > shi);
  };
    // Contour vertices (fixed on a section), grouped by the surface piece of their incident
    // triangles and the section plane they are on: a vertex is bounded by the contours of
    // its own interface (label pair) between the same two parts, not by a neighbouring
    // label's, nor by another part of the same two labels (another vessel, another bone: a
    // part seen on one section is a cap, whatever its label pair shows elsewhere;
    // docs/fairing.md "Surface pieces and parts seen once").
    const SurfacePieces sp = surface_pieces(m);
    auto pair_key = [&](std::int32_t t) { return static_cast<std::int64_t>(sp.piece[t]); };
    // The sections on which each part has a contour vertex (up to two: seen once or more).
    std::vector<std::array<std::size_t, 2>> part_seen(sp.parts, {S, S});
    std::vector<char> between(V, 0);  // bounded as between two sections of its first piece
    std::map<std::int64_t, std::vector<std::vector<Point3>>> on_plane;  // pair -> section -> points
    for (std::size_t i = 0; i < V; ++i) {
      if (!cl.c[i].on_section) continue;
      std::size_t best = 0;
      double bd = std::numeric_limits<double>::infinity();
      for (std::size_t k = 0; k < S; ++k) {
        const Vector3 n = s.sections[k].normal();
        const double d = std::abs(dot(m.vertices[i] - s.sections[k].origin, n)) / norm(n);
        if (d < bd) { bd = d; best = k; }
      }
      std::vector<std::int64_t> keys;
      for (int k = tstart[i]; k < tstart[i + 1]; ++k) {
        keys.push_back(pair_key(tv[k]));
        for (const std::int32_t part : {sp.front[tv[k]], sp.back[tv[k]]}) {
          auto& seen = part_seen[part];
          if (seen[0] == S) seen[0] = best;
          else if (seen[0] != best && seen[1] == S) seen[1] = best;
        }
      }
      std::sort(keys.begin(), keys.end());
      keys.erase(std::unique(keys.begin(), keys.end()), keys.end());
      for (std::int64_t key : keys) {
        auto& per = on_plane[key];
        if (per.empty()) per.resize(S);
        per[best].push_back(m.vertices[i]);
      }
    }
    // Free vertices by the piece of their first triangle (all their triangles are on it,
    // except on junction curves, where it is one of the pieces that meet there; the
    // strictest ball of those pieces was measured and lost on the sphere phantoms:
    // docs/fairing.md "Surface pieces and parts seen once").
    std::map<std::int64_t, std::vector<std::int32_t>> queries;
    for (std::size_t i = 0; i < V; ++i)
      if (!cl.c[i].fixed() && tstart[i + 1] > tstart[i]) queries[pair_key(tv[tstart[i]])].push_back(static_cast<std::int32_t>(i));
    for (const auto& [key, ids] : queries) {
      auto it = on_plane.find(key);
      if (it == on_plane.end()) {  // an interface no section sees: bounded like a cap
        for (std::int32_t i : ids) radius[i].radius = opt.cap_move_fraction * known_dist(m.vertices[i]);
        continue;
      }
      std::vector<Point3> qp;
      for (std::int32_t i : ids) qp.push_back(m.vertices[i]);
      std::vector<std::vector<NearestPoint>> near(S);
      for (std::size_t k = 0; k < S; ++k) near[k] = nearest_points(qp, it->second[k]);
      for (std::size_t j = 0; j < ids.size(); ++j) {
        const std::int32_t i = ids[j];
        // qa: the nearest contour vertex of the interface; qb: the nearest on another section.
        std::size_t ka = S, kb = S;
        const double inf = std::numeric_limits<double>::infinity();
        for (std::size_t k = 0; k < S; ++k)
          if (near[k][j].dist < (ka < S ? near[ka][j].dist : inf)) ka = k;
        for (std::size_t k = 0; k < S; ++k)
          if (k != ka && near[k][j].dist < (kb < S ? near[kb][j].dist : inf)) kb = k;
        const Point3 p = m.vertices[i];
        auto closed = [&](const Point3& q, std::size_t k) {
          return opt.closed_cap_fraction >= 0 && cap_closed(q, p, k, s, opt.cap_reach);
        };
        if (kb == S) {  // the interface is seen on one section only
          radius[i].radius = (closed(near[ka][j].p, ka) ? opt.closed_cap_fraction : opt.cap_move_fraction) * known_dist(p);
          continue;
        }
        const Point3 qa = near[ka][j].p, qb = near[kb][j].p;
        // Distance from p to the segment qa-qb: how far the exact partition is from the
        // straight interpolation between the two contours (the staircase, the spike);
        // plus an allowance for the curvature of a true surface between them.
        const Point3 ab = qb - qa;
        const double L2 = dot(ab, ab);
        const double t = L2 > 0 ? dot(p - qa, ab) / L2 : -1.0;
        if (t < 0 || t > 1 || beyond_every_section(p)) {
          // Beyond the contours (a cap toward the box or an empty section), or beyond every
          // section's plane: bounded by its distance to the nearest known region; the ray
          // test starts at the last contour vertex before p (qa beyond qa, qb beyond qb).
          const bool cl = t < 0 ? closed(qa, ka) : closed(qb, kb);
          radius[i].radius = (cl ? opt.closed_cap_fraction : opt.cap_move_fraction) * known_dist(p);
          continue;
        }
        const Point3 c = qa + t * ab;
        const double dev = norm(p - c);
        between[i] = 1;
        if (opt.toward_interpolant) {
          // The ball on the diameter [p, p + f (c - p)]: p may move toward the straight
          // interpolation c, not away from both it and where the exact partition put it.
          radius[i].centre = p + (0.5 * opt.max_move_fraction) * (c - p);
          radius[i].radius = 0.5 * opt.max_move_fraction * dev + opt.curvature_allowance * std::sqrt(L2);
        } else {
          radius[i].radius = opt.max_move_fraction * dev + opt.curvature_allowance * std::sqrt(L2);
        }
      }
    }
  // A part (a component of one label's surface) with contours on at most one section: its
  // shape away from that section is the fronts' guess only, so every vertex of it is a cap,
  // its junction curves too. Its own pieces are seen once, so their vertices are caps
  // already (with the closed-cap test); a vertex it shares with a neighbour's piece seen
  // twice (a junction curve) was bounded by that piece as between two sections, and moving
  // it alone shrinks the part (a stray label of 252 voxels seen on one slice lost 30% of
  // its volume, docs/fairing.md "Surface pieces and parts seen once"): it becomes an open cap.
  for (std::size_t i = 0; i < V; ++i) {
    if (!between[i]) continue;
    bool once = false;
    for (int k = tstart[i]; k < tstart[i + 1] && !once; ++k)
      for (const std::int32_t part : {sp.front[tv[k]], sp.back[tv[k]]})
        if (part_seen[part][1] == S) once = true;
    if (once) radius[i] = {m.vertices[i], opt.cap_move_fraction * known_dist(m.vertices[i])};
  }
  return radius;
}

}  // namespace

FairLevel parse_fair_level(const std::string& name, const std::string& field) {
  if (name == "none") return FairLevel::none;
  if (name == "light") return FairLevel::light;
  if (name == "full") return FairLevel::full;
  throw InputError("", std::nullopt, field, "unknown fairing level '" + name + "'",
                   "use none, light or full");
}

std::string to_string(FairLevel l) {
  switch (l) {
    case FairLevel::none: return "none";
    case FairLevel::light: return "light";
    case FairLevel::full: return "full";
  }
  return "?";
}

std::vector<VertexConstraint> classify_vertices(const InterfaceMesh& m,
                                                const sections::SectionSet& s) {
  return classify(m, s).c;
}

InterfaceMesh without_unused_vertices(const InterfaceMesh& m) {
  std::vector<std::int32_t> index(m.vertices.size(), -1);
  for (const Tri& q : m.triangles)
    for (std::int32_t x : q) index[x] = 0;
  InterfaceMesh out;
  for (std::size_t i = 0; i < m.vertices.size(); ++i)
    if (index[i] == 0) {
      index[i] = static_cast<std::int32_t>(out.vertices.size());
      out.vertices.push_back(m.vertices[i]);
    }
  out.triangles = m.triangles;
  for (Tri& q : out.triangles)
    for (std::int32_t& x : q) x = index[x];
  out.label_front = m.label_front;
  out.label_back = m.label_back;
  out.owner = m.owner;
  return out;
}

double roughness(const InterfaceMesh& m) {
  const std::vector<EdgeUse> e = edge_uses(m.triangles);
  auto normal = [&](std::int32_t t) {
    const Tri& q = m.triangles[t];
    Point3 n = cross(m.vertices[q[1]] - m.vertices[q[0]], m.vertices[q[2]] - m.vertices[q[0]]);
    if (m.label_front[t] < m.label_back[t]) n = -1.0 * n;
    return n;
  };
  double sum = 0;
  std::size_t count = 0;
  for_each_edge(e, [&](std::size_t b, std::size_t en) {
    if (en - b != 2) return;
    const std::int32_t t = e[b].tri, u = e[b + 1].tri;
    if (std::minmax(m.label_front[t], m.label_back[t]) != std::minmax(m.label_front[u], m.label_back[u]))
      return;
    const Point3 n1 = normal(t), n2 = normal(u);
    const double a = std::atan2(norm(cross(n1, n2)), dot(n1, n2));
    sum += a * a;
    ++count;
  });
  return count ? sum / static_cast<double>(count) : 0.0;
}

MinAngleStats min_angle_stats(const InterfaceMesh& m) {
  MinAngleStats st;
  if (m.triangles.empty()) return st;
  std::vector<double> a;
  a.reserve(m.triangles.size());
  for (const Tri& t : m.triangles)
    a.push_back(detail::triangle_min_angle_deg(m.vertices[t[0]], m.vertices[t[1]], m.vertices[t[2]]));
  std::sort(a.begin(), a.end());
  const std::size_t n = a.size();
  auto rank = [&](double f) {  // nearest rank: the ceil(f n)-th smallest
    const auto k = static_cast<std::size_t>(std::ceil(f * static_cast<double>(n)));
    return a[std::min(n, std::max<std::size_t>(k, 1)) - 1];
  };
  st.min_deg = a.front();
  st.p5_deg = rank(0.05);
  st.median_deg = rank(0.5);
  st.below_10 = static_cast<double>(std::lower_bound(a.begin(), a.end(), 10.0) - a.begin()) / static_cast<double>(n);
  st.below_30 = static_cast<double>(std::lower_bound(a.begin(), a.end(), 30.0) - a.begin()) / static_cast<double>(n);
  return st;
}

std::size_t winding_rule_fallback(const InterfaceMesh& input, InterfaceMesh& faired) {
  std::size_t bad = 0;
  for (const meshing::WindingViolation& v : meshing::winding_violations(faired, meshing::labels_in(faired)))
    if (v.winding != meshing::kWindingUndecided) ++bad;
  if (bad) faired = input;
  return bad;
}

FairOptions resolved(const FairOptions& in) {
  FairOptions o = in;
  const bool full = o.level == FairLevel::full;
  if (o.iterations <= 0) o.iterations = full ? 60 : 10;
  if (o.max_move_fraction < 0) o.max_move_fraction = full ? 3.0 : 1.0;
  if (o.closed_cap_fraction < -1) o.closed_cap_fraction = full ? 3.0 : -1.0;
  return o;
}

FairingResult fair_interface_mesh(const InterfaceMesh& in, const sections::SectionSet& s,
                                  const FairOptions& opt_in, const Progress& progress) {
  const FairOptions opt = resolved(opt_in);
  XSECT_CHECK(in.label_front.size() == in.triangles.size() && in.label_back.size() == in.triangles.size(),
              "interface mesh label arrays do not match its triangles");
  if (opt.level != FairLevel::none)
    XSECT_CHECK(opt.lambda > 0 && opt.lambda < 1 && opt.mu < -opt.lambda,
                "Taubin factors need 0 < lambda < 1 and mu < -lambda");
  FairingResult r;
  r.mesh = in;
  FairingStats& st = r.stats;
  st.level = opt.level;
  st.vertices_in = in.vertices.size();
  st.triangles_in = in.triangles.size();
  st.roughness_before = roughness(in);
  st.angles_before = min_angle_stats(in);
  InterfaceMesh& m = r.mesh;

  if (opt.level != FairLevel::none) {
    st.lambda = opt.lambda;
    st.mu = opt.mu;
    st.iterations = opt.iterations;
    if (opt.split_long_edges) {
      const auto t0 = std::chrono::steady_clock::now();
      progress("fair-remesh", 0);
      // The nesting guard (detail::Nesting) over the splits: their rounded midpoints are
      // checked for intersections; a closed piece they passed would not be seen (then all
      // splits are dropped: the input was valid).
      const InterfaceMesh unsplit = m;
      const detail::Nesting n0(m);
      const auto c0 = n0.canonical(n0.signature(m.vertices));
      st.edges_split = split_long_edges(m, s, opt);
      const detail::Nesting n1(m);
      if (st.edges_split > 0 && n1.canonical(n1.signature(m.vertices)) != c0) {
        m = unsplit;
        st.edges_split = 0;
        ++st.remesh_reverted;
      }
      st.seconds_remesh = seconds_since(t0);
    }
    auto t0 = std::chrono::steady_clock::now();
    const Classified cl = classify(m, s);
    st.seconds_classify = seconds_since(t0);
    const std::size_t V = m.vertices.size(), S = s.sections.size();
    std::vector<std::int8_t> side0;
    side0.reserve(V * S);
    const detail::SectionSides sides_of(s);
    for (const auto& p : m.vertices) sides_of(p, side0);
    // Remeshing (FairOptions::remesh): collapses and flips after the smoothing (and before
    // it with remesh_before). Neither moves a vertex that stays, and neither changes a
    // junction curve, so the classification stays exact (a collapsed vertex is unused).
    st.remesh = opt.remesh;
    std::vector<std::int32_t> start, nb;
    // triangles around each vertex (CSR)
    std::vector<std::int32_t> tstart(V + 1, 0), tv(3 * m.triangles.size());
    // The guard's box grid, exact points and degeneracies, kept between its rounds and steps
    // and updated for the moved vertices' triangles only (meshing::SoupDefectIndex: the
    // triangles of every vertex placed since its last call are that call's candidates, as
    // it requires); made anew for every triangulation.
    std::optional<meshing::SoupDefectIndex> guard_index;
    auto build_adjacency = [&] {
      guard_index.reset();
      vertex_neighbours(V, m.triangles, start, nb);
      std::fill(tstart.begin(), tstart.end(), 0);
      for (const Tri& q : m.triangles)
        for (int k = 0; k < 3; ++k) ++tstart[q[k] + 1];
      for (std::size_t i = 0; i < V; ++i) tstart[i + 1] += tstart[i];
      std::vector<std::int32_t> fill(tstart.begin(), tstart.end() - 1);
      for (std::size_t t = 0; t < m.triangles.size(); ++t)
        for (int k = 0; k < 3; ++k) tv[fill[m.triangles[t][k]]++] = static_cast<std::int32_t>(t);
    };
    build_adjacency();
    // Nesting guard (detail::Nesting): the signature of every closed piece of every label's
    // surface (its side of the rest, its orientation) must stay that of the input; a step or
    // a remeshing stage that changes one is damped or taken back like an intersection.
    std::optional<detail::Nesting> nest;
    const auto tn = std::chrono::steady_clock::now();
    nest.emplace(m);
    detail::Nesting::Signature sig = nest->signature(m.vertices);
    st.seconds_nesting += seconds_since(tn);

    // Displacement bound (FairOptions::max_move_fraction) around the start position.
    const std::vector<MoveBall> ball = move_balls(m, s, cl, tstart, tv, opt);
    // A collapse removes vertex i: the new fan must still come within i's allowed ball, +
    // `slack` (the surface stays within the bound where i was, up to a part of a short edge).
    auto in_ball = [&](std::int32_t i, const std::vector<Tri>& fan, double slack) {
      if (ball[i].radius < 0) return true;
      for (const Tri& q : fan)
        if (detail::point_triangle_distance(ball[i].centre, m.vertices[q[0]], m.vertices[q[1]], m.vertices[q[2]]) <=
            ball[i].radius + slack)
          return true;
      return false;
    };
    // The guards' pair filter (meshing::find_soup_defects_of): between nearly parallel
    // sections the triangles are thin along their common normal.
    const std::optional<Vector3> thin_axis = detail::principal_section_normal(s);
    auto flip_stage = [&] {
      const auto tf = std::chrono::steady_clock::now();
      // A flip or a collapse changes the surface only inside a small tetrahedron or fan,
      // which the intersection test sees; a closed piece inside it would change sides
      // unseen: then the whole stage is taken back (the state before it was valid).
      const std::vector<Tri> tris_before = m.triangles;
      const std::vector<meshing::Label> front_before = m.label_front, back_before = m.label_back;
      const std::vector<std::int32_t> owner_before = m.owner;
      const FairingStats st_before = st;
        st.edges_collapsed += detail::collapse_edges(m, cl.c, side0, S, in_ball, opt.collapse_below_deg,
                                                     opt.collapse_short_fraction, opt.collapse_slack_fraction,
                                                     opt.collapse_max_normal_deg, opt.flip_passes, &st.collapses_undone, thin_axis, opt.threads);
      st.edges_flipped += detail::flip_edges(m, cl.c, side0, S, opt.flip_max_normal_deg, opt.flip_passes,
                                             &st.flips_undone, thin_axis, opt.threads);
      if (m.triangles != tris_before) {
        const auto tn2 = std::chrono::steady_clock::now();
        detail::Nesting after(m);
        const detail::Nesting::Signature sig_after = after.signature(m.vertices);
        const bool same = after.canonical(sig_after) == nest->canonical(sig);
        st.seconds_nesting += seconds_since(tn2);
        if (same) {
          nest.emplace(std::move(after));
          sig = sig_after;
        } else {
          m.triangles = tris_before;
          m.label_front = front_before;
          m.label_back = back_before;
          m.owner = owner_before;
          st.edges_collapsed = st_before.edges_collapsed;
          st.collapses_undone = st_before.collapses_undone;
          st.edges_flipped = st_before.edges_flipped;
          st.flips_undone = st_before.flips_undone;
          ++st.remesh_reverted;
        }
      }
      st.seconds_remesh += seconds_since(tf);
    };
    // Volume keeping (FairOptions::keep_volume): the exact partition's label volumes are the
    // targets (taken before any collapse: a collapse before the smoothing cuts a little off
    // every convex corner it removes, which the keeper must not keep); the box centre keeps
    // the tetrahedron volumes well conditioned.
    const Box3 vbox = box_for(m, s);
    const detail::VolumeKeeper keeper(m, 0.5 * (vbox.min + vbox.max));
    if (opt.remesh && opt.remesh_before) {
      flip_stage();
      build_adjacency();
    }
    const std::vector<Point3> start_pos = m.vertices;
    st.max_move_fraction = opt.max_move_fraction;
    st.curvature_allowance = opt.max_move_fraction > 0 ? opt.curvature_allowance : 0;
    st.cap_move_fraction = opt.max_move_fraction > 0 ? opt.cap_move_fraction : 0;

    t0 = std::chrono::steady_clock::now();
    std::vector<Point3> d(V), trial(V), virt(V);
    std::vector<double> scale(V);
    std::vector<int> halvings(V);
    std::vector<std::array<double, 3>> allowed(V);
    std::vector<char> tri_mark;  // the guard's candidates, per triangle (scratch)
    // Target surface (FairOptions::target_sigma): the smoothed indicators of the exact
    // partition as it is before any step.
    std::optional<detail::SmoothedIndicators> field;
    std::vector<std::pair<meshing::Label, meshing::Label>> vpair(V, {-1, -1});  // single pair, else (-1, -1)
    std::vector<char> thin(V, 0);
    // Area-weighted normal of vertex i, oriented out of label `from` (triangle normals point
    // from label_back into label_front; a triangle whose back is not `from` counts reversed).
    auto label_normal = [&](std::size_t i, meshing::Label from) {
      Point3 n{0, 0, 0};
      for (int k = tstart[i]; k < tstart[i + 1]; ++k) {
        const Tri& q = m.triangles[tv[k]];
        const Point3 tn = cross(m.vertices[q[1]] - m.vertices[q[0]], m.vertices[q[2]] - m.vertices[q[0]]);
        n = m.label_back[tv[k]] == from ? n + tn : n - tn;
      }
      return n;
    };
    // ... of a single-interface vertex, from its pair's smaller label into the larger.
    auto pair_normal = [&](std::size_t i) { return label_normal(i, vpair[i].first); };
    if (opt.target_sigma > 0) {
      const auto tt = std::chrono::steady_clock::now();
      st.target_sigma = opt.target_sigma;
      st.target_spacing = opt.target_spacing > 0 ? opt.target_spacing : 0.5 * opt.target_sigma;
      field.emplace(m, vbox, st.target_sigma, st.target_spacing);
      st.target_grid_voxels = field->grid().voxel_count();
      for (std::size_t i = 0; i < V; ++i) {
        bool single = tstart[i + 1] > tstart[i];
        std::pair<meshing::Label, meshing::Label> pr{-1, -1};
        for (int k = tstart[i]; k < tstart[i + 1] && single; ++k) {
          const std::int32_t t = tv[k];
          const auto q = std::minmax(m.label_front[t], m.label_back[t]);
          if (k == tstart[i]) pr = {q.first, q.second};
          else single = pr == std::make_pair(q.first, q.second);
        }
        if (single) vpair[i] = pr;
      }
      // Thin parts (FairOptions::target_thin), judged once on the exact partition.
      if (opt.target_thin > 0)
        for (std::size_t i = 0; i < V; ++i) {
          if (cl.c[i].fixed() || vpair[i].first < 0) continue;
          const Point3 n = pair_normal(i);
          const double nl = norm(n);
          if (nl == 0) continue;
          const Point3 u = (field->sigma() / nl) * n;
          if (field->value(vpair[i].first, m.vertices[i] - u) < opt.target_thin ||
              field->value(vpair[i].second, m.vertices[i] + u) < opt.target_thin) {
            thin[i] = 1;
            ++st.thin_vertices;
          }
        }
      st.seconds_target = seconds_since(tt);
    }
    // Taubin pairs, the target steps, then (keep_volume) correction-only steps that take up
    // what the bound and the guard held back.
    // With remeshing, between the target steps and the volume-only steps: flips, the
    // tangential relaxation steps, flips again.
    const int smooth_steps = 2 * st.iterations;
    const int target_steps = field ? opt.target_steps : 0;
    const int relax_begin = smooth_steps + target_steps;
    const int relax_end = relax_begin + (opt.remesh ? opt.relax_steps : 0);
    const int steps = relax_end + (opt.keep_volume ? opt.volume_steps : 0);
    // The Laplacian target of vertex i over positions pos(j): the midpoint of its two curve
    // neighbours on a junction curve, else the mean of its neighbours (false: it has none).
    auto umbrella = [&](std::size_t i, const auto& pos, Point3& target) {
      target = {0, 0, 0};
      if (cl.c[i].on_curve) {
        target = 0.5 * (pos(cl.curve_nb[i][0]) + pos(cl.curve_nb[i][1]));
        return true;
      }
      const int n = start[i + 1] - start[i];
      if (n == 0) return false;
      for (int k = start[i]; k < start[i + 1]; ++k) target = target + pos(nb[k]);
      target = (1.0 / n) * target;
      return true;
    };
    auto here = [&](std::int32_t j) -> const Point3& { return m.vertices[j]; };
    for (int step = 0; step <= steps; ++step) {
      if (opt.remesh && (step == relax_begin || step == relax_end)) {
        guard_index.reset();  // for the new triangulation; its memory is not kept through the remeshing
        flip_stage();
        build_adjacency();
      }
      if (step == steps) break;
      progress("fair-smooth", static_cast<double>(step) / steps);
      const bool to_target = step >= smooth_steps && step < relax_begin;
      const bool relax = step >= relax_begin && step < relax_end;
      const double f = step >= smooth_steps ? 0.0 : step % 2 == 0 ? opt.lambda : opt.mu;
      // Contour vertices in the Taubin pair (FairOptions::fixed_virtual_step): at the λ step,
      // where each vertex fixed on a known region would go by its own λ step (umbrella, or
      // along its junction curve; box-face coordinates kept); the μ step's umbrellas see it
      // there, so the pair is Taubin's (I + μL)(I + λL) at every free vertex, with the mesh's
      // own curvature across the contour (not a zero one). Only contour vertices: they lie on
      // the true surface, and their umbrella spans both sides of the section. An open cap
      // held by a zero bound is not (its rim is the exact partition's, not data; measured:
      // treating it the same lowered the one-sphere fan's Dice below exact).
      const bool virtual_step = opt.fixed_virtual_step && step < smooth_steps;
      if (virtual_step && step % 2 == 0)
        for (std::size_t j = 0; j < V; ++j) {
          const VertexConstraint& c = cl.c[j];
          virt[j] = m.vertices[j];
          Point3 t;
          if (!c.on_section || c.corner || c.box_faces_count() >= 3 || !umbrella(j, here, t)) continue;
          Point3 dv = opt.lambda * (t - m.vertices[j]);
          if (c.box_faces & 3) dv.x = 0;
          if (c.box_faces & 12) dv.y = 0;
          if (c.box_faces & 48) dv.z = 0;
          virt[j] = m.vertices[j] + dv;
        }
      const bool use_virtual = virtual_step && step % 2 == 1;
      auto at = [&](std::int32_t j) -> const Point3& {
        return use_virtual && cl.c[j].on_section ? virt[j] : m.vertices[j];
      };
      std::vector<std::int32_t> moving;
      for (std::size_t i = 0; i < V; ++i) {
        d[i] = {0, 0, 0};
        allowed[i] = {0, 0, 0};
        const VertexConstraint& c = cl.c[i];
        if (c.fixed() || thin[i]) continue;
        Point3 target;
        if (!umbrella(i, at, target)) continue;
        Point3 di = f * (target - m.vertices[i]);
        if (relax) {
          // Tangential relaxation: toward the area-weighted centroid of the vertex's
          // triangles, within its tangent plane (normal: area-weighted, oriented by the
          // labels); a junction-curve vertex along its curve (toward the midpoint of its two
          // curve neighbours, projected on the chord between them).
          di = {0, 0, 0};
          if (c.on_curve) {
            const Point3 q0 = m.vertices[cl.curve_nb[i][0]], q1 = m.vertices[cl.curve_nb[i][1]];
            const Point3 tg = q1 - q0;
            const double tl2 = dot(tg, tg);
            if (tl2 > 0) di = (opt.relax_factor * dot(0.5 * (q0 + q1) - m.vertices[i], tg) / tl2) * tg;
          } else {
            Point3 cen{0, 0, 0};
            double area = 0;
            for (int k = tstart[i]; k < tstart[i + 1]; ++k) {
              const Tri& q = m.triangles[tv[k]];
              const double ar =
                  norm(cross(m.vertices[q[1]] - m.vertices[q[0]], m.vertices[q[2]] - m.vertices[q[0]]));
              cen = cen + (ar / 3) * (m.vertices[q[0]] + m.vertices[q[1]] + m.vertices[q[2]]);
              area += ar;
            }
            const Point3 n =
                label_normal(i, std::min(m.label_front[tv[tstart[i]]], m.label_back[tv[tstart[i]]]));
            const double nl2 = dot(n, n);
            if (area > 0 && nl2 > 0) {
              const Point3 w = (1.0 / area) * cen - m.vertices[i];
              di = opt.relax_factor * (w - (dot(w, n) / nl2) * n);
            }
          }
        }
        if (to_target) {
          // Along the vertex normal (area-weighted, from the pair's smaller label into the
          // larger) onto the zero of the smoothed indicators' difference.
          di = {0, 0, 0};
          if (!c.on_curve && vpair[i].first >= 0) {
            const Point3 n = pair_normal(i);
            const double nl = norm(n);
            std::optional<Point3> z;
            if (nl > 0)
              z = field->zero_along(m.vertices[i], (1.0 / nl) * n, vpair[i].first, vpair[i].second,
                                     3 * field->sigma());
            if (z) {
              di = *z - m.vertices[i];
              ++st.target_moves;
            } else {
              ++st.target_missing;
            }
          }
        }
        std::array<double, 3> a = {1, 1, 1};
        if (c.box_faces & 3) di.x = 0, a[0] = 0;
        if (c.box_faces & 12) di.y = 0, a[1] = 0;
        if (c.box_faces & 48) di.z = 0, a[2] = 0;
        // On a section plane (outside its known region): the side rule below lets it move
        // only within the plane; for an axis-aligned plane that is a coordinate, otherwise
        // the vertex stays.
        bool stays = false;
        for (std::size_t k = 0; k < S && !stays; ++k) {
          if (side0[i * S + k] != 0) continue;
          const Vector3 n = s.sections[k].normal();
          if (n.y == 0 && n.z == 0) di.x = 0, a[0] = 0;
          else if (n.x == 0 && n.z == 0) di.y = 0, a[1] = 0;
          else if (n.x == 0 && n.y == 0) di.z = 0, a[2] = 0;
          else stays = true;
        }
        if (stays) continue;
        // The volume correction moves free surface vertices only: a junction-curve vertex
        // keeps its 1D step (the curve is where three labels' volumes meet).
        if (!c.on_curve) allowed[i] = a;
        d[i] = di;
      }
      if (opt.keep_volume && !relax) {  // tangential steps keep the volume to first order
        const std::vector<Point3> corr = keeper.correction(m.vertices, m, d, allowed);
        for (std::size_t i = 0; i < V; ++i) d[i] = d[i] + corr[i];
      }
      for (std::size_t i = 0; i < V; ++i)
        if (!(d[i].x == 0 && d[i].y == 0 && d[i].z == 0)) moving.push_back(static_cast<std::int32_t>(i));
      std::fill(scale.begin(), scale.end(), 0.0);
      for (std::int32_t i : moving) { scale[i] = 1; halvings[i] = 0; }
      if (moving.empty()) continue;
      trial = m.vertices;
      detail::Nesting::Signature trial_sig;
      // Counts of the side rule's loop, per chunk of it (summed in chunk order).
      struct StepCounts {
        std::size_t bounded = 0, halved = 0, undone = 0;
      };
      // trial[i] from scale[i], pulled back onto the displacement bound's ball.
      auto place = [&](std::int32_t i, StepCounts& n) {
        trial[i] = m.vertices[i] + scale[i] * d[i];
        if (scale[i] == 0 || ball[i].radius < 0) return;
        // Pull back toward the start along the segment start -> trial onto the ball's
        // sphere (the start is inside): a coordinate equal to the start's (box face,
        // axis-aligned section plane) stays bit-identical.
        const Point3 w = trial[i] - start_pos[i];
        const double R = ball[i].radius;
        bool pulled = false;
        if (ball[i].centre == start_pos[i]) {  // centred ball: scale the offset
          const double r = norm(w);
          if ((pulled = r > R)) trial[i] = start_pos[i] + (R / r) * w;
        } else {  // the larger root t of |a + t w| = R (a = start - centre, |a| <= R), in [0, 1]
          const Point3 a = start_pos[i] - ball[i].centre, off = trial[i] - ball[i].centre;
          const double ww = dot(w, w), aw = dot(a, w);
          if ((pulled = dot(off, off) > R * R && ww > 0)) {
            const double disc = std::max(0.0, aw * aw - ww * (dot(a, a) - R * R));
            trial[i] = start_pos[i] + std::clamp((std::sqrt(disc) - aw) / ww, 0.0, 1.0) * w;
          }
        }
        if (pulled && scale[i] == 1 && halvings[i] == 0) ++n.bounded;
      };
      // A vertex never changes its side of a section plane: the labels seen on every
      // section (inside and outside its known region) stay those of the input.
      auto keeps_sides = [&](std::int32_t i, std::vector<std::int8_t>& sides) {
        sides.clear();
        sides_of(trial[i], sides);
        return std::equal(sides.begin(), sides.end(), side0.begin() + static_cast<std::ptrdiff_t>(i * S));
      };
      auto halve_or_undo = [&](std::int32_t i, StepCounts& n) {
        if (++halvings[i] > opt.max_halvings) {
          scale[i] = 0;
          ++n.undone;
        } else {
          scale[i] *= 0.5;
          ++n.halved;
        }
      };
      std::vector<std::int32_t> active = moving;  // vertices whose trial position changed
      for (;;) {
        // The side rule first, each vertex alone, before any intersection test: a full step
        // that would take its vertex across section planes slides along them (the components
        // along their normals removed, as a vertex on an axis-aligned plane moves within it);
        // a step that still changes a side is halved, then undone. Testing a state in which a
        // vertex crossed a plane would also blame the neighbours its crossing meets and cost
        // a guard round for what the vertex's own sides decide (a dense sweep of parallel
        // frames ~1 um apart, docs/fairing.md "Known failures": 99.9% of the defects found
        // were such crossings, and nearly every step there crossed a plane).
        // Each vertex's rule reads only the start state and writes only its own d, trial,
        // scale and halvings: the active vertices run in chunks on the pool (FairOptions::
        // threads), each chunk with its own counts, added in chunk order.
        const std::size_t nchunks = detail::chunk_count(active.size(), opt.threads, 256);
        std::vector<StepCounts> counts(nchunks);
        meshing::parallel_for(nchunks, opt.threads, [&](std::size_t ch) {
        StepCounts& n = counts[ch];
        std::vector<std::int8_t> sides;
        const std::size_t cb = active.size() * ch / nchunks, ce = active.size() * (ch + 1) / nchunks;
        for (std::size_t ai = cb; ai < ce; ++ai) {
          const std::int32_t i = active[ai];
          place(i, n);
          if (scale[i] == 1 && halvings[i] == 0 && !keeps_sides(i, sides)) {
            std::array<Vector3, 3> basis;  // orthonormal, spanning the crossed planes' normals
            std::size_t nb = 0;
            for (std::size_t k = 0; k < S && nb < 3; ++k) {
              if (side0[i * S + k] == 0 || sides[k] == side0[i * S + k]) continue;
              const Vector3 n0 = s.sections[k].normal();
              Vector3 n = n0;
              for (std::size_t j = 0; j < nb; ++j) n = n - dot(n, basis[j]) * basis[j];
              // (a normal parallel to those already taken adds nothing; doubles choose the
              // direction of the slide, the exact side test below still decides)
              const double nl = norm(n);
              if (nl > 1e-6 * norm(n0)) basis[nb++] = (1.0 / nl) * n;
            }
            if (nb == 3) d[i] = {0, 0, 0};
            for (std::size_t j = 0; j < nb && nb < 3; ++j) d[i] = d[i] - dot(d[i], basis[j]) * basis[j];
            place(i, n);
          }
          while (scale[i] != 0 && !keeps_sides(i, sides)) {
            halve_or_undo(i, n);
            place(i, n);
          }
        }
        });
        for (const StepCounts& n : counts) {
          st.steps_bounded += n.bounded;
          st.steps_halved += n.halved;
          st.steps_undone += n.undone;
        }
        std::vector<std::int32_t> bad_vertices;
        // The candidates: the active vertices' triangles, sorted, each once. Many (a step's
        // first round: every triangle, ~3 times): marked and read in order, O(T); few: sorted.
        std::vector<std::int32_t> cand;
        for (std::int32_t i : active)
          for (int k = tstart[i]; k < tstart[i + 1]; ++k) cand.push_back(tv[k]);
        if (8 * cand.size() >= m.triangles.size()) {
          tri_mark.assign(m.triangles.size(), 0);
          for (std::int32_t t : cand) tri_mark[t] = 1;
          cand.clear();
          for (std::size_t t = 0; t < tri_mark.size(); ++t)
            if (tri_mark[t]) cand.push_back(static_cast<std::int32_t>(t));
        } else {
          std::sort(cand.begin(), cand.end());
          cand.erase(std::unique(cand.begin(), cand.end()), cand.end());
        }
        if (!guard_index) guard_index.emplace(m.triangles, thin_axis, opt.threads);
        for (const auto& [a, b] : guard_index->defects_of(trial, cand))
          for (std::int32_t t : {a, b})
            for (std::int32_t v : m.triangles[t])
              if (scale[v] > 0) bad_vertices.push_back(v);
        if (bad_vertices.empty()) {
          // No intersection: the nesting guard. A changed group was passed (or passed a
          // piece) during the step: blame its moving vertices and those of every triangle
          // whose swept box (old and trial corners) meets the group's swept box — a
          // triangle that sweeps over the group's representative is one of them.
          const auto tn3 = std::chrono::steady_clock::now();
          trial_sig = nest->signature(trial);
          st.seconds_nesting += seconds_since(tn3);
          std::vector<Box3> changed;
          auto extend = [](Box3& b, const Point3& p) {
            b.min = {std::min(b.min.x, p.x), std::min(b.min.y, p.y), std::min(b.min.z, p.z)};
            b.max = {std::max(b.max.x, p.x), std::max(b.max.y, p.y), std::max(b.max.z, p.z)};
          };
          for (std::size_t g = 0; g < trial_sig.size(); ++g) {
            if (trial_sig[g] == sig[g]) continue;
            const auto& gv = nest->group_vertices(g);
            Box3 b{m.vertices[gv[0]], m.vertices[gv[0]]};
            for (std::int32_t v : gv) {
              extend(b, m.vertices[v]);
              extend(b, trial[v]);
              if (scale[v] > 0) bad_vertices.push_back(v);
            }
            changed.push_back(b);
          }
          if (changed.empty()) break;
          for (const Tri& q : m.triangles) {
            Box3 b{m.vertices[q[0]], m.vertices[q[0]]};
            for (std::int32_t v : q) {
              extend(b, m.vertices[v]);
              extend(b, trial[v]);
            }
            for (const Box3& c : changed)
              if (b.min.x <= c.max.x && c.min.x <= b.max.x && b.min.y <= c.max.y && c.min.y <= b.max.y &&
                  b.min.z <= c.max.z && c.min.z <= b.max.z) {
                for (std::int32_t v : q)
                  if (scale[v] > 0) bad_vertices.push_back(v);
                break;
              }
          }
          if (bad_vertices.empty())  // cannot happen (something moved across): every moving vertex
            for (std::int32_t v : moving)
              if (scale[v] > 0) bad_vertices.push_back(v);
          st.nesting_blamed += bad_vertices.size();
          if (bad_vertices.empty()) break;  // nothing moves: the state is the valid previous one
        }
        std::sort(bad_vertices.begin(), bad_vertices.end());
        bad_vertices.erase(std::unique(bad_vertices.begin(), bad_vertices.end()), bad_vertices.end());
        StepCounts guard_counts;
        for (std::int32_t v : bad_vertices) halve_or_undo(v, guard_counts);
        st.steps_halved += guard_counts.halved;
        st.steps_undone += guard_counts.undone;
        active = bad_vertices;
      }
      m.vertices = trial;
      sig = std::move(trial_sig);
    }
    st.seconds_smooth = seconds_since(t0);
    st.keep_volume = opt.keep_volume;
    const std::vector<double> v1 = keeper.volumes(m.vertices, m);
    for (std::size_t l = 0; l < v1.size(); ++l)
      if (keeper.target()[l] != 0)
        st.max_volume_change = std::max(st.max_volume_change, std::abs(v1[l] / keeper.target()[l] - 1));
    for (const auto& c : cl.c) {
      if (c.on_section) ++st.fixed_on_section;
      else if (c.corner) ++st.fixed_corners;
      else if (c.on_curve) ++st.curve_vertices;
      else if (c.box_faces) ++st.box_face_vertices;
      else ++st.free_vertices;
    }
  }
  if (opt.level != FairLevel::none) {
    const auto t0 = std::chrono::steady_clock::now();
    st.winding_violations = winding_rule_fallback(in, m);
    st.fell_back = st.winding_violations > 0;
    st.seconds_winding = seconds_since(t0);
  }
  double sum = 0;
  std::vector<char> used(m.vertices.size(), 0);  // a vertex removed by a collapse is unused
  for (const Tri& q : m.triangles)
    for (std::int32_t x : q) used[x] = 1;
  std::size_t counted = 0;
  for (std::size_t i = 0; i < in.vertices.size(); ++i) {
    if (!used[i]) continue;
    const double mv = norm(m.vertices[i] - in.vertices[i]);
    st.max_move_mm = std::max(st.max_move_mm, mv);
    sum += mv;
    ++counted;
  }
  st.mean_move_mm = counted ? sum / static_cast<double>(counted) : 0;
  st.vertices_out = static_cast<std::size_t>(std::count(used.begin(), used.end(), 1));  // collapsed ones not counted
  st.triangles_out = m.triangles.size();
  if (opt.level == FairLevel::none) {  // the mesh is the input: its measures are known
    st.roughness_after = st.roughness_before;
    st.angles_after = st.angles_before;
  } else {
    st.roughness_after = roughness(m);
    st.angles_after = min_angle_stats(m);
  }
  if (opt.level != FairLevel::none) progress("fair-smooth", 1);  // none: nothing was smoothed
  return r;
}

}  // namespace xsect::fairing
