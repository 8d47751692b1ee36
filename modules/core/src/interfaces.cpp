// Interfaces between labels: per-plane overlay of cell faces (internal/interfaces_overlay.h).
#include <CGAL/box_intersection_d.h>
#include <CGAL/intersections.h>

#include <algorithm>
#include <atomic>

#include "internal/diagram_parallel.h"
#include "internal/interfaces_overlay.h"
#include "xsect/common/errors.h"

namespace xsect::core::internal {
namespace {

/// A convex polygon on plane `plane`, edge k (v[k] -> v[k+1]) on plane edge[k].
struct FacePolygon {
  std::vector<K::Point_3> v;
  std::vector<VertexPlanes> vp;      ///< defining planes of v (empty if unknown)
  std::vector<int> edge;             ///< plane id of the neighbouring face across each edge
  std::vector<OrientedPlane> bound;  ///< the same planes oriented outward of the cell
  CGAL::Bbox_3 bbox;
  int cell = 0;
  std::int32_t label = 0;
};

/// Clips `p` (on plane `on`) by the closed negative side of `h`. Returns false if the
/// result is not two-dimensional.
bool clip_polygon(FacePolygon& p, int on, OrientedPlane h, const PlaneTable& t) {
  const std::size_t n = p.v.size();
  const bool implicit = p.vp.size() == n;
  std::vector<signed char> s;
  const auto [neg, pos] = vertex_sides(p.v, p.vp, h, t, s);
  if (!neg) return false;
  if (!pos) return true;
  FacePolygon q;
  auto cut = [&](std::size_t k) {
    // The polygon's plane, its edge's plane and h (separating the edge's end points
    // strictly) meet in exactly one point.
    if (implicit) q.vp.push_back({on, p.edge[k], h.id});
    return three_plane_point({on, p.edge[k], h.id}, t);
  };
  auto keep = [&](std::size_t k) {
    q.v.push_back(p.v[k]);
    if (implicit) q.vp.push_back(p.vp[k]);
  };
  for (std::size_t k = 0; k < n; ++k) {
    const std::size_t l = (k + 1) % n;
    if (s[k] < 0) {
      keep(k);
      q.edge.push_back(p.edge[k]);
      if (s[l] > 0) {
        q.v.push_back(cut(k));
        q.edge.push_back(h.id);
      }
    } else if (s[k] == 0) {
      keep(k);
      q.edge.push_back(s[l] > 0 ? h.id : p.edge[k]);
    } else if (s[l] < 0) {
      q.v.push_back(cut(k));
      q.edge.push_back(p.edge[k]);
    }
  }
  XSECT_CHECK(q.v.size() >= 3, "clipped polygon lost its area");
  p.v = std::move(q.v);
  p.vp = std::move(q.vp);
  p.edge = std::move(q.edge);
  return true;
}

bool overlaps(const CGAL::Bbox_3& a, const CGAL::Bbox_3& b) {
  return a.xmin() <= b.xmax() && b.xmin() <= a.xmax() && a.ymin() <= b.ymax() &&
         b.ymin() <= a.ymax() && a.zmin() <= b.zmax() && b.zmin() <= a.zmax();
}

}  // namespace

std::vector<InterfaceRegion> compute_interfaces(const Diagram& d, const std::vector<Piece>& pieces,
                                                int threads, std::size_t* overlays,
                                                const Progress& progress) {
  // Faces by plane: [0] = cells on the negative side of the canonical plane, [1] = positive.
  std::vector<std::array<std::vector<FacePolygon>, 2>> by_plane(d.planes.size());
  std::vector<int> edge_face;  // directed edge (a, b) -> face, dense nv x nv, reused
  for (std::size_t ci = 0; ci < d.cells.size(); ++ci) {
    const ConvexPolyhedron& c = d.cells[ci].poly;
    const std::size_t nv = c.vertices.size();
    edge_face.assign(nv * nv, -1);
    for (std::size_t fi = 0; fi < c.faces.size(); ++fi) {
      const auto& l = c.faces[fi].loop;
      for (std::size_t k = 0; k < l.size(); ++k)
        edge_face[std::size_t(l[k]) * nv + std::size_t(l[(k + 1) % l.size()])] = static_cast<int>(fi);
    }
    const std::int32_t label = d.cells[ci].label;
    for (const auto& f : c.faces) {
      FacePolygon p;
      p.cell = static_cast<int>(ci);
      p.label = label;
      const std::size_t n = f.loop.size();
      p.v.reserve(n);
      p.vp.reserve(n);
      p.edge.reserve(n);
      p.bound.reserve(n);
      for (std::size_t k = 0; k < n; ++k) {
        const int a = f.loop[k], b = f.loop[(k + 1) % n];
        const int twin = edge_face[std::size_t(b) * nv + std::size_t(a)];
        XSECT_CHECK(twin >= 0, "cell edge without a twin");
        p.v.push_back(c.vertices[a]);
        if (c.vplanes.size() == c.vertices.size()) p.vp.push_back(c.vplanes[std::size_t(a)]);
        p.edge.push_back(c.faces[std::size_t(twin)].plane.id);
        p.bound.push_back(c.faces[std::size_t(twin)].plane);
        p.bbox = k == 0 ? c.vertices[a].bbox() : p.bbox + c.vertices[a].bbox();
      }
      by_plane[f.plane.id][f.plane.flip ? 1 : 0].push_back(std::move(p));
    }
  }
  std::vector<char> is_box(d.planes.size(), 0);
  for (const auto& b : d.box_planes) is_box[b.id] = 1;

  const std::size_t np = by_plane.size();
  std::vector<std::vector<InterfaceRegion>> out(np);
  std::vector<char> overlaid(np, 0);
  std::atomic<std::size_t> done{0};
  parallel_for(np, threads, [&](std::size_t pl) {
    const auto& below = by_plane[pl][0];
    const auto& above = by_plane[pl][1];
    auto section_of = [&](const FacePolygon& f) { return pieces[d.cells[f.cell].owner].section; };
    if (is_box[pl]) {
      // One side is outside the box: label 0. Emit each face outward (cell = back).
      for (int side = 0; side < 2; ++side)
        for (const auto& f : by_plane[pl][side])
          if (f.label != 0)
            out[pl].push_back({f.v, f.edge, {static_cast<int>(pl), side == 1}, 0, f.label, section_of(f)});
    } else {
      // Candidate pairs (closed boxes overlapping, labels different) by CGAL's box
      // intersection: a section plane holds thousands of faces on each side, and the test
      // of all pairs was ~20% of a 100-section reconstruction. Processed in (below, above)
      // index order, so the output is that of the nested loop over all pairs.
      std::vector<std::pair<std::size_t, std::size_t>> pairs;
      if (below.size() * above.size() <= 256) {
        for (std::size_t i = 0; i < below.size(); ++i)
          for (std::size_t j = 0; j < above.size(); ++j)
            if (below[i].label != above[j].label && overlaps(below[i].bbox, above[j].bbox)) pairs.emplace_back(i, j);
      } else {
        using Box = CGAL::Box_intersection_d::Box_with_info_d<double, 3, std::size_t>;
        std::vector<Box> bb, ab;
        bb.reserve(below.size());
        ab.reserve(above.size());
        for (std::size_t i = 0; i < below.size(); ++i) bb.emplace_back(below[i].bbox, i);
        for (std::size_t j = 0; j < above.size(); ++j) ab.emplace_back(above[j].bbox, j);
        CGAL::box_intersection_d(bb.begin(), bb.end(), ab.begin(), ab.end(), [&](const Box& x, const Box& y) {
          if (below[x.info()].label != above[y.info()].label) pairs.emplace_back(x.info(), y.info());
        });
        std::sort(pairs.begin(), pairs.end());
      }
      for (const auto& [ia, ib] : pairs) {
          const FacePolygon& a = below[ia];
          const FacePolygon& b = above[ib];
          overlaid[pl] = 1;
          FacePolygon r = a;
          bool ok = true;
          const ConvexPolyhedron& ca = d.cells[std::size_t(a.cell)].poly;
          for (const auto& h : b.bound) {
            // r lies in cell a: a face of a on h's plane decides without predicates (the
            // vertices on that plane would otherwise force exact evaluation).
            const int fs = face_side(ca, h);
            if (fs < 0) continue;
            if (fs > 0 || !clip_polygon(r, static_cast<int>(pl), h, d.planes)) {
              ok = false;
              break;
            }
          }
          // The section reported for the triangles: a's owner, or b's if a has co-owners
          // (informational only: conform keeps contour edges by plane, not by owner).
          if (ok)
            out[pl].push_back({std::move(r.v), std::move(r.edge), {static_cast<int>(pl), false}, b.label, a.label,
                               d.cells[std::size_t(a.cell)].co_owners.empty() ? section_of(a) : section_of(b)});
        }
    }
    const std::size_t k = ++done;
    if (threads <= 1) progress("interfaces", double(k) / double(np));
  });
  progress("interfaces", 1.0);
  std::vector<InterfaceRegion> all;
  std::size_t count = 0;
  for (std::size_t pl = 0; pl < np; ++pl) {
    count += overlaid[pl];
    for (auto& r : out[pl]) all.push_back(std::move(r));
  }
  if (overlays) *overlays = count;
  return all;
}

}  // namespace xsect::core::internal
