// Interfaces between labels: per-plane overlay of cell faces (internal/interfaces_overlay.h).
#include <CGAL/box_intersection_d.h>
#include <CGAL/intersections.h>

#include <algorithm>
#include <atomic>
#include <memory>
#include <optional>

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
  int cell = 0;
  std::int32_t label = 0;
};

enum class Clipped { empty, unchanged, cut };

/// Clips `p` (on plane `on`) by the closed negative side of `h`: `empty` if the result is
/// not two-dimensional, `unchanged` if p is on that side, else `cut` with the result in `q`
/// (p itself is not copied: most pairs are decided without a cut).
Clipped clip_polygon(const FacePolygon& p, int on, OrientedPlane h, const PlaneTable& t, FacePolygon& q) {
  const std::size_t n = p.v.size();
  const bool implicit = p.vp.size() == n;
  thread_local std::vector<signed char> s;
  const auto [neg, pos] = vertex_sides(p.v, p.vp, h, t, s);
  if (!neg) return Clipped::empty;
  if (!pos) return Clipped::unchanged;
  q.v.clear();
  q.vp.clear();
  q.edge.clear();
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
  return Clipped::cut;
}

bool overlaps(const CGAL::Bbox_3& a, const CGAL::Bbox_3& b) {
  return a.xmin() <= b.xmax() && b.xmin() <= a.xmax() && a.ymin() <= b.ymax() &&
         b.ymin() <= a.ymax() && a.zmin() <= b.zmax() && b.zmin() <= a.zmax();
}

/// A cell face as found on its plane: enough for the pair search; its polygon is built
/// only if it meets a face of another label on the other side (most faces do not).
/// Trivial (no initializers): the table of all faces is allocated uninitialized and first
/// written on the pool (a serially zeroed table was ~0.4 s of page faults at 100 sections).
struct FaceRef {
  double box[6];  ///< xmin, ymin, zmin, xmax, ymax, zmax
  int cell, face;
  std::int32_t label;
  CGAL::Bbox_3 bbox() const { return {box[0], box[1], box[2], box[3], box[4], box[5]}; }
};

/// The faces of one side of one plane: a range of the face table.
struct FaceSpan {
  const FaceRef* first = nullptr;
  std::size_t n = 0;
  std::size_t size() const { return n; }
  const FaceRef& operator[](std::size_t i) const { return first[i]; }
  const FaceRef* begin() const { return first; }
  const FaceRef* end() const { return first + n; }
};

/// The polygon of face `fi` of cell `ci`, with the plane of the neighbouring face across
/// every edge.
FacePolygon face_polygon(const Diagram& d, int ci, int fi) {
  const DiagramCell& cell = d.cells[std::size_t(ci)];
  const ConvexPolyhedron& c = cell.poly;
  const auto& l = c.faces[std::size_t(fi)].loop;
  const std::size_t n = l.size();
  FacePolygon p;
  p.cell = ci;
  p.label = cell.label;
  p.v.reserve(n);
  p.vp.reserve(n);
  p.edge.reserve(n);
  p.bound.reserve(n);
  // The twin face of edge k (l[k] -> l[k+1]) holds the directed edge (l[k+1], l[k]): one
  // pass over the other faces' edges, with the position in l of every vertex of the face
  // (scanning the faces once per edge was ~15% of the stage at 100 sections).
  thread_local std::vector<int> at;  // vertex -> position in l, or -1
  at.assign(c.vertices.size(), -1);
  for (std::size_t k = 0; k < n; ++k) at[std::size_t(l[k])] = int(k);
  thread_local std::vector<int> twin;
  twin.assign(n, -1);
  for (std::size_t g = 0; g < c.faces.size(); ++g) {
    if (int(g) == fi) continue;
    const auto& m = c.faces[g].loop;
    for (std::size_t j = 0, mm = m.size(); j < mm; ++j) {
      // m[j] -> m[j+1] is the twin of l[k] -> l[k+1] if m[j] = l[k+1] and m[j+1] = l[k].
      const int k = at[std::size_t(m[(j + 1) % mm])];
      if (k >= 0 && l[(std::size_t(k) + 1) % n] == m[j] && twin[std::size_t(k)] < 0) twin[std::size_t(k)] = int(g);
    }
  }
  for (std::size_t k = 0; k < n; ++k) {
    XSECT_CHECK(twin[k] >= 0, "cell edge without a twin");
    const int a = l[k];
    p.v.push_back(c.vertices[std::size_t(a)]);
    if (c.vplanes.size() == c.vertices.size()) p.vp.push_back(c.vplanes[std::size_t(a)]);
    p.edge.push_back(c.faces[std::size_t(twin[k])].plane.id);
    p.bound.push_back(c.faces[std::size_t(twin[k])].plane);
  }
  return p;
}

}  // namespace

std::vector<InterfaceRegion> compute_interfaces(const Diagram& d, const std::vector<Piece>& pieces,
                                                int threads, std::size_t* overlays,
                                                const Progress& progress) {
  // Faces by plane: [0] = cells on the negative side of the canonical plane, [1] = positive;
  // each list in (cell, face) order. A serial pass counts and gives every face its slot
  // (plane ids only); the boxes (every vertex's approximation read once per cell, not once
  // per face it is on) are computed and stored in parallel. Also per plane and side: the
  // one label of all its faces, or -1 if they have several (kMixed).
  constexpr std::int32_t kNone = -2, kMixed = -1;
  const std::size_t nc = d.cells.size();
  std::vector<std::size_t> first_face(nc + 1, 0);
  for (std::size_t ci = 0; ci < nc; ++ci) first_face[ci + 1] = first_face[ci] + d.cells[ci].poly.faces.size();
  std::vector<std::uint32_t> slot(first_face[nc]);
  std::vector<std::array<std::uint32_t, 2>> face_count(d.planes.size(), {0, 0});
  std::vector<std::array<std::int32_t, 2>> side_label(d.planes.size(), {kNone, kNone});
  for (std::size_t ci = 0; ci < nc; ++ci) {
    const std::int32_t label = d.cells[ci].label;
    const auto& faces = d.cells[ci].poly.faces;
    for (std::size_t fi = 0; fi < faces.size(); ++fi) {
      const std::size_t id = std::size_t(faces[fi].plane.id), side = faces[fi].plane.flip ? 1 : 0;
      slot[first_face[ci] + fi] = face_count[id][side]++;
      std::int32_t& l = side_label[id][side];
      l = l == kNone || l == label ? label : kMixed;
    }
  }
  std::vector<char> is_box(d.planes.size(), 0);
  for (const auto& b : d.box_planes) is_box[b.id] = 1;
  // A plane (not of the box) with one label on both sides has no interface: its faces are
  // not stored (no box, no table entry).
  auto no_interface = [&](std::size_t id) {
    return !is_box[id] && side_label[id][0] >= 0 && side_label[id][0] == side_label[id][1];
  };
  std::vector<std::array<std::size_t, 2>> base(d.planes.size());
  std::size_t stored = 0;
  for (std::size_t id = 0; id < d.planes.size(); ++id)
    for (int side = 0; side < 2; ++side) {
      base[id][side] = stored;
      if (!no_interface(id)) stored += face_count[id][side];
    }
  const std::unique_ptr<FaceRef[]> table(new FaceRef[stored]);  // uninitialized (trivial type)
  std::vector<std::array<FaceSpan, 2>> by_plane(d.planes.size());
  for (std::size_t id = 0; id < by_plane.size(); ++id)
    if (!no_interface(id))
      for (int side = 0; side < 2; ++side) by_plane[id][side] = {table.get() + base[id][side], face_count[id][side]};
  face_count.clear();
  parallel_for(nc, threads, [&](std::size_t ci) {
    const ConvexPolyhedron& c = d.cells[ci].poly;
    thread_local std::vector<CGAL::Bbox_3> vbox;
    vbox.clear();
    for (const auto& v : c.vertices) vbox.push_back(approx_bbox(v));
    for (std::size_t fi = 0; fi < c.faces.size(); ++fi) {
      const auto& f = c.faces[fi];
      const std::size_t id = std::size_t(f.plane.id);
      if (no_interface(id)) continue;
      CGAL::Bbox_3 bb = vbox[std::size_t(f.loop[0])];
      for (int v : f.loop) bb += vbox[std::size_t(v)];
      FaceRef& r = table[base[id][f.plane.flip ? 1 : 0] + slot[first_face[ci] + fi]];
      r = {{bb.xmin(), bb.ymin(), bb.zmin(), bb.xmax(), bb.ymax(), bb.zmax()}, int(ci), int(fi), d.cells[ci].label};
    }
  });
  slot.clear();

  const std::size_t np = by_plane.size();
  std::vector<std::vector<InterfaceRegion>> out(np);
  std::vector<char> overlaid(np, 0);
  std::atomic<std::size_t> done{0};
  parallel_for(np, threads, [&](std::size_t pl) {
    const auto& below = by_plane[pl][0];
    const auto& above = by_plane[pl][1];
    auto section_of = [&](int cell) { return pieces[d.cells[std::size_t(cell)].owner].section; };
    if (is_box[pl]) {
      // One side is outside the box: label 0. Emit each face outward (cell = back).
      for (int side = 0; side < 2; ++side)
        for (const auto& f : by_plane[pl][side])
          if (f.label != 0) {
            FacePolygon q = face_polygon(d, f.cell, f.face);
            out[pl].push_back({std::move(q.v), std::move(q.edge), {static_cast<int>(pl), side == 1}, 0, f.label,
                               section_of(f.cell)});
          }
    } else {
      // Candidate pairs (closed boxes overlapping, labels different) by CGAL's box
      // intersection: a section plane holds thousands of faces on each side, and the test
      // of all pairs was ~20% of a 100-section reconstruction. Processed in (below, above)
      // index order, so the output is that of the nested loop over all pairs.
      // A side whose faces all carry one label L: the faces of label L on the other side
      // are in no pair (most planes inside one label's region have nothing to overlay).
      const std::int32_t below_label = side_label[pl][0], above_label = side_label[pl][1];
      std::vector<std::pair<std::size_t, std::size_t>> pairs;
      if (below_label >= 0 && below_label == above_label) {
        // one label on both sides: no interface
      } else if (below.size() * above.size() <= 256) {
        for (std::size_t i = 0; i < below.size(); ++i)
          for (std::size_t j = 0; j < above.size(); ++j)
            if (below[i].label != above[j].label && overlaps(below[i].bbox(), above[j].bbox())) pairs.emplace_back(i, j);
      } else {
        // One search per label L of the side with fewer labels: its faces of label L
        // against the other side's faces of other labels. Most overlapping boxes are faces
        // of one label (4 in 5 at 40 sections), which a single search reports and drops.
        using Box = CGAL::Box_intersection_d::Box_with_info_d<double, 3, std::size_t>;
        auto labels_of = [](const FaceSpan& fs) {
          std::vector<std::int32_t> ls;
          for (const auto& f : fs)
            if (std::find(ls.begin(), ls.end(), f.label) == ls.end()) ls.push_back(f.label);
          return ls;
        };
        const std::vector<std::int32_t> lb = labels_of(below), la = labels_of(above);
        const bool by_below = lb.size() <= la.size();
        std::vector<Box> bb, ab;
        for (const std::int32_t l : by_below ? lb : la) {
          bb.clear();
          ab.clear();
          // The faces of label l first; of the other side's faces only those whose box
          // meets the union of their boxes can be in a pair (a label's faces on a plane
          // are mostly one compact region: most faces of the other side are dropped here,
          // not in the search).
          const FaceSpan& mine = by_below ? below : above;
          const FaceSpan& other = by_below ? above : below;
          std::vector<Box>& mb = by_below ? bb : ab;
          std::vector<Box>& ob = by_below ? ab : bb;
          CGAL::Bbox_3 reach;  // empty
          for (std::size_t i = 0; i < mine.size(); ++i)
            if (mine[i].label == l) {
              mb.emplace_back(mine[i].bbox(), i);
              reach += mine[i].bbox();
            }
          for (std::size_t j = 0; j < other.size(); ++j)
            if (other[j].label != l && overlaps(other[j].bbox(), reach)) ob.emplace_back(other[j].bbox(), j);
          if (bb.empty() || ab.empty()) continue;
          CGAL::box_intersection_d(bb.begin(), bb.end(), ab.begin(), ab.end(),
                                   [&](const Box& x, const Box& y) { pairs.emplace_back(x.info(), y.info()); });
        }
        std::sort(pairs.begin(), pairs.end());
      }
      // Polygons only of the faces in a pair: `a` for one run of equal ia at a time (pairs
      // are sorted by it), the faces above once each.
      std::vector<std::optional<FacePolygon>> above_poly(pairs.empty() ? 0 : above.size());
      std::optional<FacePolygon> a_poly;
      std::size_t a_index = below.size();
      for (const auto& [ia, ib] : pairs) {
          if (ia != a_index) {
            a_poly = face_polygon(d, below[ia].cell, below[ia].face);
            a_index = ia;
          }
          if (!above_poly[ib]) above_poly[ib] = face_polygon(d, above[ib].cell, above[ib].face);
          const FacePolygon& a = *a_poly;
          const FacePolygon& b = *above_poly[ib];
          overlaid[pl] = 1;
          // The part of a inside b: a itself until a bound of b cuts it (two buffers, the
          // current part and the next).
          const FacePolygon* r = &a;
          FacePolygon buf[2];
          int next = 0;
          bool ok = true;
          const ConvexPolyhedron& ca = d.cells[std::size_t(a.cell)].poly;
          for (const auto& h : b.bound) {
            // r lies in cell a: a face of a on h's plane decides without predicates (the
            // vertices on that plane would otherwise force exact evaluation).
            const int fs = face_side(ca, h);
            if (fs < 0) continue;
            const Clipped c = fs > 0 ? Clipped::empty : clip_polygon(*r, static_cast<int>(pl), h, d.planes, buf[next]);
            if (c == Clipped::empty) {
              ok = false;
              break;
            }
            if (c == Clipped::cut) {
              r = &buf[next];
              next ^= 1;
            }
          }
          // The section reported for the triangles: a's owner, or b's if a has co-owners
          // (informational only: conform keeps contour edges by plane, not by owner).
          if (ok) {
            const int section = d.cells[std::size_t(a.cell)].co_owners.empty() ? section_of(a.cell) : section_of(b.cell);
            if (r == &a)
              out[pl].push_back({a.v, a.edge, {static_cast<int>(pl), false}, b.label, a.label, section});
            else
              out[pl].push_back({std::move(buf[next ^ 1].v), std::move(buf[next ^ 1].edge), {static_cast<int>(pl), false},
                                 b.label, a.label, section});
          }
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
