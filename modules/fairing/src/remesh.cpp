// Edge flips of the fairing's remeshing (fair.h FairOptions::remesh, internal.h flip_edges).
//
// Why our own flips and not CGAL::Polygon_mesh_processing::isotropic_remeshing: PMP works on
// a manifold FaceGraph, and the interface mesh is one non-manifold mesh whose junction
// curves carry three or more triangles per edge. Remeshing it with PMP means cutting it into
// one Surface_mesh per interface patch, protecting every patch boundary (the junction curves,
// the box-face borders, every edge between two vertices fixed on a known region), and
// gluing the patches back by vertex identity; PMP then still moves vertices by
// tangential relaxation without our displacement bound, side rule or cross-patch
// intersection guard, and it splits and collapses with no notion of a section's known
// region. Flips need none of that: they change no vertex, so every fixed vertex stays bit
// identical by construction, and the validator's own predicate (find_soup_defects_of)
// decides whether a batch of them is kept.
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <iterator>
#include <limits>
#include <map>
#include <unordered_set>

#include "internal.h"
#include "xsect/common/errors.h"
#include "xsect/meshing/parallel.h"
#include "xsect/meshing/soup_defects.h"

namespace xsect::fairing::detail {
namespace {

using meshing::InterfaceMesh;
using meshing::Tri;
using K = CGAL::Epick;  // predicates only (exact on the double coordinates)

std::uint64_t edge_key(std::int32_t a, std::int32_t b) {
  const auto lo = static_cast<std::uint32_t>(std::min(a, b)), hi = static_cast<std::uint32_t>(std::max(a, b));
  return (static_cast<std::uint64_t>(lo) << 32) | hi;
}

K::Point_3 kp(const Point3& p) { return {p.x, p.y, p.z}; }

/// Angle between two (unnormalised) normals, degrees; 180 for a zero normal.
double normal_angle_deg(const Point3& n1, const Point3& n2) {
  if (norm(n1) == 0 || norm(n2) == 0) return 180;
  return std::atan2(norm(cross(n1, n2)), dot(n1, n2)) * (180.0 / 3.14159265358979323846);
}

/// A flip of edge (a, b): t1 = (a, b, x) (a → b in t1), t2 uses b → a with y opposite
/// (t2 reversed, labels swapped, when it ran a → b). After: t1 = (a, y, x), t2 = (y, b, x),
/// both with t1's labels.
struct Flip {
  double quality;  ///< the old pair's smaller minimum angle (worst first)
  std::int32_t t1, t2, a, b, x, y;
  Tri old1, old2;
  meshing::Label front2, back2;
};

}  // namespace

std::size_t flip_edges(InterfaceMesh& m, const std::vector<VertexConstraint>& c,
                       const std::vector<std::int8_t>& side0, std::size_t S, double max_normal_deg,
                       int passes, std::size_t* undone, const std::optional<Vector3>& thin_axis, int threads) {
  std::size_t kept = 0;
  const auto& v = m.vertices;
  auto tri_box = [&](const Tri& q) {
    return static_cast<std::uint8_t>(c[q[0]].box_faces & c[q[1]].box_faces & c[q[2]].box_faces);
  };
  auto tri_normal = [&](std::int32_t p, std::int32_t q, std::int32_t r) {
    return cross(v[q] - v[p], v[r] - v[p]);
  };
  for (int pass = 0; pass < passes; ++pass) {
    const std::vector<EdgeUse> e = edge_uses(m.triangles);
    // The edges of the pass's start are e's runs (sorted: a binary search); the flips
    // applied in the pass remove and add a few (a hash set of all of them per pass was ~4% of
    // the frog's fairing, perf 2026-12-14).
    std::unordered_set<std::uint64_t> added, removed;
    auto at_start = [&](std::int32_t p, std::int32_t q) {
      const std::int32_t lo = std::min(p, q), hi = std::max(p, q);
      const auto it = std::lower_bound(e.begin(), e.end(), std::make_pair(lo, hi), [](const EdgeUse& u, const std::pair<std::int32_t, std::int32_t>& k) {
        return u.lo != k.first ? u.lo < k.first : u.hi < k.second;
      });
      return it != e.end() && it->lo == lo && it->hi == hi;
    };
    auto has_edge = [&](std::int32_t p, std::int32_t q) {
      const std::uint64_t k = edge_key(p, q);
      return added.count(k) || (!removed.count(k) && at_start(p, q));
    };
    // Each triangle's smallest angle at the pass's start (the old pair's quality).
    std::vector<double> tmin(m.triangles.size());
    meshing::parallel_for(m.triangles.size(), threads, [&](std::size_t t) {
      const Tri& q = m.triangles[t];
      tmin[t] = triangle_min_angle_deg(v[q[0]], v[q[1]], v[q[2]]);
    });
    // The candidate flip of every edge (each reads the pass's start only), the edges cut
    // into chunks on the pool, each chunk's candidates apart, joined in chunk order: the
    // order of one thread.
    auto consider = [&](std::size_t bgn, std::size_t end, std::vector<Flip>& cands) {
      if (end - bgn != 2) return;  // a junction curve (or a border)
      const std::int32_t t1 = e[bgn].tri, t2 = e[bgn + 1].tri;
      std::int32_t a = e[bgn].lo, b = e[bgn].hi;
      // Never an edge between two vertices on a section's known region: a contour edge
      // (the validator requires it as a mesh edge) may be one.
      if (c[a].on_section && c[b].on_section) return;
      const Tri& q1 = m.triangles[t1];
      const Tri& q2 = m.triangles[t2];
      if (std::minmax(m.label_front[t1], m.label_back[t1]) != std::minmax(m.label_front[t2], m.label_back[t2]))
        return;
      const std::uint8_t box = tri_box(q1);
      if (tri_box(q2) != box) return;
      // A box edge (both ends on a box face the triangles are not on).
      if ((c[a].box_faces & c[b].box_faces & ~box) != 0) return;
      auto runs = [](const Tri& q, std::int32_t p, std::int32_t r) {  // q has p -> r
        for (int k = 0; k < 3; ++k)
          if (q[k] == p && q[(k + 1) % 3] == r) return true;
        return false;
      };
      if (!runs(q1, a, b)) std::swap(a, b);
      if (!runs(q1, a, b)) return;
      // t2 runs b -> a with t1's labels, or a -> b with them swapped (the other orientation):
      // either way both new triangles take t1's orientation and labels.
      if (runs(q2, b, a)) {
        if (m.label_front[t2] != m.label_front[t1]) return;
      } else if (!runs(q2, a, b) || m.label_front[t2] != m.label_back[t1]) {
        return;
      }
      auto opposite = [&](const Tri& q) {
        for (std::int32_t w : q)
          if (w != a && w != b) return w;
        return std::int32_t{-1};
      };
      const std::int32_t x = opposite(q1), y = opposite(q2);
      if (x < 0 || y < 0 || x == y || at_start(x, y)) return;
      const Tri n1{a, y, x}, n2{y, b, x};
      if (tri_box(n1) != box || tri_box(n2) != box) return;
      // No section plane separates two of the four vertices: the flip changes the surface
      // only inside the tetrahedron (a, b, x, y), so what every section plane cuts stays.
      for (std::size_t k = 0; k < S; ++k) {
        bool pos = false, neg = false;
        for (std::int32_t w : {a, b, x, y}) {
          pos = pos || side0[w * S + k] > 0;
          neg = neg || side0[w * S + k] < 0;
        }
        if (pos && neg) return;
      }
      // (the smallest angle of a triangle does not depend on the order of its corners, bit
      // for bit: each angle is atan2(|u × w|, u · w) of the two edges at its corner, and
      // swapping u and w negates the cross product exactly and keeps the dot product)
      const double before = std::min(tmin[t1], tmin[t2]);
      const double after = std::min(triangle_min_angle_deg(v[a], v[y], v[x]), triangle_min_angle_deg(v[y], v[b], v[x]));
      // Strictly better (a margin so that no sequence of flips can cycle).
      if (!(after > before + 1e-6)) return;
      if (normal_angle_deg(tri_normal(a, b, x), tri_normal(b, a, y)) > max_normal_deg ||
          normal_angle_deg(tri_normal(a, y, x), tri_normal(y, b, x)) > max_normal_deg)
        return;
      // A coplanar quad (section's known region, box face, flat facet): the flip keeps
      // both triangles in that plane and covering the same quad only if it is strictly
      // convex (its diagonals cross inside). Exact.
      const K::Point_3 A = kp(v[a]), B = kp(v[b]), X = kp(v[x]), Y = kp(v[y]);
      if (CGAL::orientation(A, B, X, Y) == CGAL::COPLANAR &&
          (CGAL::coplanar_orientation(A, B, X, Y) != CGAL::NEGATIVE ||
           CGAL::coplanar_orientation(X, Y, A, B) != CGAL::NEGATIVE))
        return;
      cands.push_back({before, t1, t2, a, b, x, y, q1, q2, m.label_front[t2], m.label_back[t2]});
    };
    std::vector<std::size_t> runs;  // the first use of every edge, then e.size()
    for_each_edge(e, [&](std::size_t bgn, std::size_t) { runs.push_back(bgn); });
    runs.push_back(e.size());
    const std::size_t R = runs.size() - 1, nchunks = chunk_count(R, threads, 1024);
    std::vector<std::vector<Flip>> part(nchunks);
    meshing::parallel_for(nchunks, threads, [&](std::size_t ch) {
      for (std::size_t r = R * ch / nchunks, re = R * (ch + 1) / nchunks; r < re; ++r)
        consider(runs[r], runs[r + 1], part[ch]);
    });
    std::vector<Flip> cands;
    for (std::vector<Flip>& p : part) cands.insert(cands.end(), p.begin(), p.end());
    std::sort(cands.begin(), cands.end(), [](const Flip& p, const Flip& q) { return p.quality < q.quality; });
    std::vector<char> used(m.triangles.size(), 0);
    std::vector<Flip> applied;
    for (const Flip& f : cands) {
      if (used[f.t1] || used[f.t2] || has_edge(f.x, f.y)) continue;
      used[f.t1] = used[f.t2] = 1;
      added.erase(edge_key(f.a, f.b));
      removed.insert(edge_key(f.a, f.b));
      removed.erase(edge_key(f.x, f.y));
      added.insert(edge_key(f.x, f.y));
      m.triangles[f.t1] = {f.a, f.y, f.x};
      m.triangles[f.t2] = {f.y, f.b, f.x};
      m.label_front[f.t2] = m.label_front[f.t1];
      m.label_back[f.t2] = m.label_back[f.t1];
      applied.push_back(f);
    }
    // The guard: the new triangles against the whole mesh (validator's predicate, vertex
    // identity by index as in the smoothing guard). A flip in a defect is taken back; the
    // restored triangles were valid before, so this ends with a valid mesh.
    std::vector<char> on(applied.size(), 1);
    std::vector<std::int32_t> owner_flip(m.triangles.size(), -1);  // triangle -> flip
    for (std::size_t i = 0; i < applied.size(); ++i) {
      owner_flip[applied[i].t1] = static_cast<std::int32_t>(i);
      owner_flip[applied[i].t2] = static_cast<std::int32_t>(i);
    }
    for (;;) {
      std::vector<std::int32_t> created;
      for (std::size_t i = 0; i < applied.size(); ++i)
        if (on[i]) {
          created.push_back(applied[i].t1);
          created.push_back(applied[i].t2);
        }
      const auto defects =
          meshing::find_soup_defects_of(m.vertices, m.triangles, created, meshing::VertexIdentity::index, thin_axis, threads);
      if (defects.empty()) break;
      std::size_t taken_back = 0;
      for (const auto& [t, u] : defects)
        for (std::int32_t w : {t, u}) {
          const std::int32_t k = owner_flip[w];
          if (k < 0 || !on[k]) continue;
          const Flip& f = applied[k];
          on[k] = 0;
          m.triangles[f.t1] = f.old1;
          m.triangles[f.t2] = f.old2;
          m.label_front[f.t2] = f.front2;
          m.label_back[f.t2] = f.back2;
          ++taken_back;
          if (undone) ++*undone;
        }
      XSECT_CHECK(taken_back > 0, "flip guard: a defect among triangles no flip created");
    }
    const auto n = static_cast<std::size_t>(std::count(on.begin(), on.end(), 1));
    kept += n;
    if (n == 0) break;
  }
  return kept;
}

std::size_t collapse_edges(InterfaceMesh& m, const std::vector<VertexConstraint>& c,
                           const std::vector<std::int8_t>& side0, std::size_t S,
                           const std::function<bool(std::int32_t, const std::vector<Tri>&, double)>& may_replace,
                           double below_deg, double short_fraction, double slack_fraction, double max_normal_deg,
                           int passes,
                           std::size_t* undone, const std::optional<Vector3>& thin_axis, int threads) {
  std::size_t kept = 0;
  const auto& v = m.vertices;
  const std::size_t V = v.size();
  auto tri_normal = [&](const Tri& q) { return cross(v[q[1]] - v[q[0]], v[q[2]] - v[q[0]]); };
  auto tri_min = [&](const Tri& q) { return triangle_min_angle_deg(v[q[0]], v[q[1]], v[q[2]]); };
  // A vertex that may be removed: free (not fixed, not on a junction curve, on no box face)
  // and strictly on one side of every section plane.
  auto removable = [&](std::int32_t u) {
    if (c[u].fixed() || c[u].on_curve || c[u].box_faces) return false;
    for (std::size_t k = 0; k < S; ++k)
      if (side0[u * S + k] == 0) return false;
    return true;
  };
  for (int pass = 0; pass < passes; ++pass) {
    // Triangles around each vertex (ascending), neighbours of each vertex (sorted, unique),
    // as two CSR arrays (a vector per vertex and pass was ~3% of the frog's fairing).
    std::vector<std::int32_t> vt_start(V + 1, 0), vt_list(3 * m.triangles.size());
    for (const Tri& q : m.triangles)
      for (std::int32_t x : q) ++vt_start[x + 1];
    for (std::size_t i = 0; i < V; ++i) vt_start[i + 1] += vt_start[i];
    std::vector<std::int32_t> nb_start(V + 1, 0), nb_list(6 * m.triangles.size());
    {
      std::vector<std::int32_t> vt_fill(vt_start.begin(), vt_start.end() - 1), nb_fill(V);
      for (std::size_t i = 0; i < V; ++i) nb_fill[i] = 2 * vt_start[i];
      for (std::size_t t = 0; t < m.triangles.size(); ++t)
        for (int k = 0; k < 3; ++k) {
          const Tri& q = m.triangles[t];
          vt_list[vt_fill[q[k]]++] = static_cast<std::int32_t>(t);
          nb_list[nb_fill[q[k]]++] = q[(k + 1) % 3];
          nb_list[nb_fill[q[k]]++] = q[(k + 2) % 3];
        }
      std::int32_t o = 0;  // each vertex's neighbours sorted, unique, packed
      for (std::size_t i = 0; i < V; ++i) {
        const auto b = nb_list.begin() + 2 * vt_start[i], e = nb_list.begin() + 2 * vt_start[i + 1];
        std::sort(b, e);
        const auto u = std::unique(b, e);
        nb_start[i] = o;
        for (auto x = b; x != u; ++x) nb_list[o++] = *x;  // o <= x: a forward copy
      }
      nb_start[V] = o;
    }
    struct Span {  // a vertex's run of a CSR array
      const std::int32_t *b, *e;
      const std::int32_t* begin() const { return b; }
      const std::int32_t* end() const { return e; }
      std::size_t size() const { return static_cast<std::size_t>(e - b); }
    };
    auto vt = [&](std::int32_t u) { return Span{vt_list.data() + vt_start[u], vt_list.data() + vt_start[u + 1]}; };
    auto nbr = [&](std::int32_t u) { return Span{nb_list.data() + nb_start[u], nb_list.data() + nb_start[u + 1]}; };
    struct Collapse {
      double quality;
      std::int32_t u, w;  // u is removed, its triangles go to w (w keeps its position)
    };
    double short2 = 0;  // (short_fraction × the median edge length)²
    {
      std::vector<double> len2;
      for (const Tri& q : m.triangles)
        for (int k = 0; k < 3; ++k) {
          const Point3 d = v[q[(k + 1) % 3]] - v[q[k]];
          len2.push_back(dot(d, d));
        }
      if (!len2.empty()) {
        std::nth_element(len2.begin(), len2.begin() + len2.size() / 2, len2.end());
        short2 = short_fraction * short_fraction * len2[len2.size() / 2];
      }
    }
    // Each triangle's smallest angle, once per pass (the candidates' stars read it; a star
    // changed by a collapse of this pass has only locked vertices, so no later candidate
    // reads it).
    std::vector<double> tmin(m.triangles.size());
    meshing::parallel_for(m.triangles.size(), threads, [&](std::size_t t) { tmin[t] = tri_min(m.triangles[t]); });
    std::vector<Collapse> cands;
    for (std::size_t t = 0; t < m.triangles.size(); ++t) {
      const Tri& q = m.triangles[t];
      const double qmin = tmin[t];
      if (!(qmin < below_deg)) continue;
      // the shortest edge of a sliver
      int k = 0;
      double best = std::numeric_limits<double>::infinity();
      for (int j = 0; j < 3; ++j) {
        const Point3 d = v[q[(j + 1) % 3]] - v[q[j]];
        if (dot(d, d) < best) { best = dot(d, d); k = j; }
      }
      for (int dir = 0; dir < 2; ++dir) {
        const std::int32_t u = dir ? q[(k + 1) % 3] : q[k], w = dir ? q[k] : q[(k + 1) % 3];
        if (removable(u)) cands.push_back({qmin, u, w});
      }
    }
    std::sort(cands.begin(), cands.end(), [](const Collapse& a, const Collapse& b) {
      return a.quality != b.quality ? a.quality < b.quality : a.u < b.u;
    });
    std::vector<char> locked(V, 0), dead(m.triangles.size(), 0);
    struct Applied {
      std::int32_t u;
      std::vector<std::int32_t> tris;  // u's triangles (those containing w are dead now)
      std::vector<Tri> old;
    };
    std::vector<Applied> applied;
    for (const Collapse& cd : cands) {
      const std::int32_t u = cd.u, w = cd.w;
      if (locked[u] || locked[w]) continue;
      bool free = true;
      for (std::int32_t x : nbr(u)) free = free && !locked[x];
      if (!free) continue;
      const Span star = vt(u);
      // u is a manifold vertex inside one patch (every edge at u has two triangles of one
      // label pair: it is not on a junction curve); its link must be one cycle.
      if (star.size() != nbr(u).size() || star.size() < 3) continue;
      {
        std::map<std::int32_t, std::vector<std::int32_t>> link;
        for (std::int32_t t : star) {
          std::int32_t p = -1, r = -1;
          for (std::int32_t x : m.triangles[t])
            if (x != u) (p < 0 ? p : r) = x;
          link[p].push_back(r);
          link[r].push_back(p);
        }
        bool ok = link.size() == star.size();
        for (const auto& [x, ys] : link) ok = ok && ys.size() == 2;
        if (!ok) continue;
        std::size_t seen = 1;  // walk the cycle
        std::int32_t prev = link.begin()->first, cur = link.begin()->second[0];
        while (cur != link.begin()->first && seen <= star.size()) {
          const auto& ys = link[cur];
          const std::int32_t nx = ys[0] == prev ? ys[1] : ys[0];
          prev = cur;
          cur = nx;
          ++seen;
        }
        if (seen != star.size()) continue;
      }
      // The link condition: u and w share exactly the two vertices opposite edge (u, w).
      std::vector<std::int32_t> common;
      std::set_intersection(nbr(u).begin(), nbr(u).end(), nbr(w).begin(), nbr(w).end(), std::back_inserter(common));
      std::vector<std::int32_t> opp;
      for (std::int32_t t : star) {
        const Tri& q = m.triangles[t];
        if (q[0] == w || q[1] == w || q[2] == w)
          for (std::int32_t x : q)
            if (x != u && x != w) opp.push_back(x);
      }
      std::sort(opp.begin(), opp.end());
      if (opp.size() != 2 || common != opp) continue;
      // No section plane separates two vertices of u's star (w is one of them): the
      // surface changes only inside the star's hull, so what every section plane cuts stays.
      bool sides_ok = true;
      for (std::size_t k = 0; k < S && sides_ok; ++k) {
        bool pos = side0[u * S + k] > 0, neg = side0[u * S + k] < 0;
        for (std::int32_t x : nbr(u)) {
          pos = pos || side0[x * S + k] > 0;
          neg = neg || side0[x * S + k] < 0;
        }
        sides_ok = !(pos && neg);
      }
      if (!sides_ok) continue;
      // Better: the new fan's smallest angle above the old star's; each new triangle within
      // max_normal_deg of the one it replaces; none on a box face.
      double before = 180, after = 180;
      int slivers_before = 0, slivers_after = 0;
      bool ok = true;
      for (std::int32_t t : star) {
        const Tri& q = m.triangles[t];
        before = std::min(before, tmin[t]);
        slivers_before += tmin[t] < below_deg;
        if (q[0] == w || q[1] == w || q[2] == w) continue;
        Tri nq = q;
        for (auto& x : nq)
          if (x == u) x = w;
        const double nmin = tri_min(nq);
        after = std::min(after, nmin);
        slivers_after += nmin < below_deg;
        ok = ok && normal_angle_deg(tri_normal(q), tri_normal(nq)) <= max_normal_deg &&
             (c[nq[0]].box_faces & c[nq[1]].box_faces & c[nq[2]].box_faces) == 0;
      }
      // Fewer slivers, the smallest angle not smaller (so collapses cannot cycle).
      if (!ok || slivers_after >= slivers_before || after < before) continue;
      std::vector<Tri> fan;
      for (std::int32_t t : star) {
        Tri nq = m.triangles[t];
        if (nq[0] == w || nq[1] == w || nq[2] == w) continue;
        for (auto& x : nq)
          if (x == u) x = w;
        fan.push_back(nq);
      }
      // The bound: the new fan must come within u's allowed ball (radius r) plus, for an
      // edge shorter than short_fraction × the median edge length, slack_fraction × |u − w|:
      // where the surface moves by a small part of a short edge (a needle's tip in its
      // neighbours' surface) the collapse may go even with r = 0 (an open cap), but not where
      // it cuts a crease or a corner (a flat cap's corner, a prism's edge: the fan passes far
      // from u).
      const Point3 uw = v[w] - v[u];
      const double slack = dot(uw, uw) <= short2 ? slack_fraction * std::sqrt(dot(uw, uw)) : 0.0;
      if (!may_replace(u, fan, slack)) continue;
      Applied a{u, std::vector<std::int32_t>(star.begin(), star.end()), {}};
      for (std::int32_t t : star) {
        a.old.push_back(m.triangles[t]);
        Tri& q = m.triangles[t];
        if (q[0] == w || q[1] == w || q[2] == w) {
          dead[t] = 1;
        } else {
          for (auto& x : q)
            if (x == u) x = w;
        }
      }
      locked[u] = locked[w] = 1;
      for (std::int32_t x : nbr(u)) locked[x] = 1;
      applied.push_back(std::move(a));
    }
    if (applied.empty()) break;
    // The guard, as for flips: the moved triangles against the mesh without the dead ones.
    std::vector<char> on(applied.size(), 1);
    std::vector<std::int32_t> of(m.triangles.size(), -1);  // triangle -> collapse
    for (std::size_t i = 0; i < applied.size(); ++i)
      for (std::int32_t t : applied[i].tris) of[t] = static_cast<std::int32_t>(i);
    for (;;) {
      std::vector<Tri> tris;
      std::vector<std::int32_t> back, cand;  // compact index -> triangle
      for (std::size_t t = 0; t < m.triangles.size(); ++t) {
        if (dead[t]) continue;
        if (of[t] >= 0 && on[of[t]]) cand.push_back(static_cast<std::int32_t>(tris.size()));
        back.push_back(static_cast<std::int32_t>(t));
        tris.push_back(m.triangles[t]);
      }
      const auto defects = meshing::find_soup_defects_of(m.vertices, tris, cand, meshing::VertexIdentity::index, thin_axis, threads);
      if (defects.empty()) break;
      std::size_t taken_back = 0;
      for (const auto& [t, u] : defects)
        for (std::int32_t x : {t, u}) {
          const std::int32_t k = of[back[x]];
          if (k < 0 || !on[k]) continue;
          const Applied& a = applied[k];
          on[k] = 0;
          for (std::size_t j = 0; j < a.tris.size(); ++j) {
            m.triangles[a.tris[j]] = a.old[j];
            dead[a.tris[j]] = 0;
          }
          ++taken_back;
          if (undone) ++*undone;
        }
      XSECT_CHECK(taken_back > 0, "collapse guard: a defect among triangles no collapse changed");
    }
    // Drop the dead triangles (the removed vertex stays in `vertices`, unreferenced).
    std::size_t o = 0;
    for (std::size_t t = 0; t < m.triangles.size(); ++t) {
      if (dead[t]) continue;
      m.triangles[o] = m.triangles[t];
      m.label_front[o] = m.label_front[t];
      m.label_back[o] = m.label_back[t];
      if (!m.owner.empty()) m.owner[o] = m.owner[t];
      ++o;
    }
    m.triangles.resize(o);
    m.label_front.resize(o);
    m.label_back.resize(o);
    if (!m.owner.empty()) m.owner.resize(o);
    const auto n = static_cast<std::size_t>(std::count(on.begin(), on.end(), 1));
    kept += n;
    if (n == 0) break;
  }
  return kept;
}

}  // namespace xsect::fairing::detail
