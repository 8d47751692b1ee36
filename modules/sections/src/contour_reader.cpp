// CycleGrouping `.contour` reader: per plane a labelled planar edge graph; its faces are
// built exactly (CGAL Arrangement_2, Epeck) and become labelled regions.
//
// Format: n_planes; per plane `a b c d`, `n_vertices n_edges`, the vertices in 3D, then
// edges `v0 v1 labelA labelB` (0-based vertex indices; the labels on the two sides).
// Findings on the 9 sample files (docs/sections.md):
//  - the CycleGrouping samples satisfy a x + b y + c z + d = 0, but
//    eight_15_from_mesh.contour (written by another tool) satisfies a x + b y + c z = d.
//    The reader takes, per plane, the convention the vertices satisfy (and notes it).
//  - labelA is the label on the LEFT of v0 -> v1 seen from the normal (a, b, c), i.e. on
//    the side n x (v1 - v0); labelB on the right. Every sample agrees (outer rings and
//    holes, both edge directions). The reader checks this on every edge of every face.
#include <algorithm>
#include <cmath>
#include <map>
#include <set>

#include <CGAL/Arr_curve_data_traits_2.h>
#include <CGAL/Arr_segment_traits_2.h>
#include <CGAL/Arrangement_2.h>
#include <CGAL/Exact_predicates_exact_constructions_kernel.h>

#include "internal/plane_frame.h"
#include "xsect/common/errors.h"
#include "xsect/sections/io.h"

namespace xsect::sections {
namespace {

using K = CGAL::Epeck;
using EPoint = K::Point_2;

/// Labels on the two sides of an edge oriented left to right (lexicographic xy), and the
/// input edge it comes from; `conflict` when overlapping input edges disagree.
struct EdgeLabels {
  Label left = 0, right = 0;
  long long edge = -1;
  bool conflict = false;
};
struct MergeLabels {
  EdgeLabels operator()(const EdgeLabels& a, const EdgeLabels& b) const {
    EdgeLabels m = a;
    m.conflict = a.conflict || b.conflict || a.left != b.left || a.right != b.right;
    if (m.conflict && b.edge > a.edge) m.edge = b.edge;
    return m;
  }
};
using SegTraits = CGAL::Arr_segment_traits_2<K>;
using Traits = CGAL::Arr_curve_data_traits_2<SegTraits, EdgeLabels, MergeLabels>;
using Arrangement = CGAL::Arrangement_2<Traits>;

std::string fmt(const EPoint& p) {
  char b[96];
  std::snprintf(b, sizeof b, "(%.10g, %.10g)", CGAL::to_double(p.x()), CGAL::to_double(p.y()));
  return b;
}

Ring2 ring_of(Arrangement::Ccb_halfedge_const_circulator first) {
  Ring2 r;
  auto h = first;
  do {
    const EPoint& p = h->source()->point();
    r.push_back({CGAL::to_double(p.x()), CGAL::to_double(p.y())});
  } while (++h != first);
  return r;
}

}  // namespace

SectionSet read_contour(const std::string& path, ReadNotes* notes) {
  internal::Tokens tk(path);
  const auto n_planes = tk.next_int("number of planes", 1, 1000000);
  SectionSet out;
  std::set<Label> used;
  double worst_dev = 0;
  std::string worst_plane;
  std::size_t minus_d_planes = 0, skipped_same = 0, skipped_zero = 0;
  for (long long p = 0; p < n_planes; ++p) {
    const std::string sid = "plane" + std::to_string(p + 1);
    const double a = tk.next_double("plane a"), b = tk.next_double("plane b"),
                 c = tk.next_double("plane c"), d = tk.next_double("plane d");
    const Vector3 N{a, b, c};
    const double nn = dot(N, N);
    if (!(nn > 0) || !std::isfinite(nn)) tk.fail("plane normal (a, b, c) is zero or too large", sid);
    const auto nv = tk.next_int("number of vertices", 0, 100000000);
    const auto ne = tk.next_int("number of edges", 0, 100000000);
    std::vector<Point3> verts(static_cast<std::size_t>(nv));
    Point3 centroid{0, 0, 0};
    double res_plus = 0, res_minus = 0;
    for (auto& v : verts) {
      v.x = tk.next_double("vertex x");
      v.y = tk.next_double("vertex y");
      v.z = tk.next_double("vertex z");
      centroid = centroid + v;
      res_plus = std::max(res_plus, std::fabs(dot(N, v) + d));
      res_minus = std::max(res_minus, std::fabs(dot(N, v) - d));
    }
    const double offset = res_minus < res_plus ? -d : d;  // plane: N.x + offset = 0
    if (res_minus < res_plus) ++minus_d_planes;
    const double dev = std::min(res_plus, res_minus) / std::sqrt(nn);
    if (dev > worst_dev) {
      worst_dev = dev;
      worst_plane = sid;
    }
    Section sec;
    sec.id = sid;
    const auto fr = internal::canonical_frame(N);
    sec.u = fr.u;
    sec.v = fr.v;
    const Point3 cen = nv > 0 ? (1.0 / static_cast<double>(nv)) * centroid : Point3{0, 0, 0};
    sec.origin = cen - ((dot(N, cen) + offset) / nn) * N;
    std::vector<EPoint> uv;
    uv.reserve(verts.size());
    for (const auto& v : verts) {
      const Point2 q = sec.to_plane(v);
      uv.emplace_back(q.x, q.y);
    }
    std::vector<Traits::Curve_2> curves;
    curves.reserve(static_cast<std::size_t>(ne));
    for (long long e = 0; e < ne; ++e) {
      const auto i0 = tk.next_int("edge vertex v0", 0, nv - 1);
      const auto i1 = tk.next_int("edge vertex v1", 0, nv - 1);
      const auto la = tk.next_int("edge labelA", 0, 2147483647);
      const auto lb = tk.next_int("edge labelB", 0, 2147483647);
      if (la == lb) {
        ++skipped_same;  // no boundary between two equal labels
        continue;
      }
      const EPoint& s = uv[static_cast<std::size_t>(i0)];
      const EPoint& t = uv[static_cast<std::size_t>(i1)];
      const CGAL::Comparison_result cmp = CGAL::compare_xy(s, t);
      if (cmp == CGAL::EQUAL) {
        ++skipped_zero;
        continue;
      }
      // Left of v0->v1 seen from the file's normal is labelA; our n may point the other way.
      Label left = static_cast<Label>(fr.flipped ? lb : la);
      Label right = static_cast<Label>(fr.flipped ? la : lb);
      if (cmp == CGAL::LARGER) std::swap(left, right);  // orient the data left to right
      curves.emplace_back(K::Segment_2(s, t), EdgeLabels{left, right, e, false});
      used.insert(left);
      used.insert(right);
    }
    Arrangement arr;
    CGAL::insert(arr, curves.begin(), curves.end());
    auto edge_name = [](long long e) { return "edges[" + std::to_string(e) + "]"; };
    for (auto e = arr.edges_begin(); e != arr.edges_end(); ++e)
      if (e->curve().data().conflict)
        throw InputError(path, sid, edge_name(e->curve().data().edge),
                         "overlapping edges disagree about their labels (near " +
                             fmt(e->source()->point()) + ")");
    // Each face's label from its bounding halfedges; all of them must agree.
    for (auto f = arr.faces_begin(); f != arr.faces_end(); ++f) {
      std::optional<Label> label;
      long long first_edge = -1;
      auto scan = [&](Arrangement::Ccb_halfedge_const_circulator first) {
        auto h = first;
        do {
          const EdgeLabels& el = h->curve().data();
          const Label l = h->direction() == CGAL::ARR_LEFT_TO_RIGHT ? el.left : el.right;
          if (!label) {
            label = l;
            first_edge = el.edge;
          } else if (*label != l) {
            throw InputError(path, sid, edge_name(el.edge),
                             "inconsistent labels: this edge puts label " + std::to_string(l) +
                                 " on a face that " + edge_name(first_edge) + " labels " +
                                 std::to_string(*label) + " (near " + fmt(h->source()->point()) + ")",
                             "crossing or dangling edges, or a wrong labelA/labelB order");
          }
        } while (++h != first);
      };
      if (f->has_outer_ccb()) scan(f->outer_ccb());
      for (auto it = f->inner_ccbs_begin(); it != f->inner_ccbs_end(); ++it) scan(*it);
      if (f->is_unbounded()) {
        if (label && *label != 0)
          throw InputError(path, sid, edge_name(first_edge),
                           "the outside of all contours gets label " + std::to_string(*label) +
                               ", expected 0",
                           "labelA is the label on the left of v0->v1 seen from (a, b, c)");
        continue;
      }
      XSECT_CHECK(label.has_value(), "bounded face without edges");
      if (*label == 0) continue;
      Region r;
      r.label = *label;
      r.shape.outer = ring_of(f->outer_ccb());
      for (auto it = f->inner_ccbs_begin(); it != f->inner_ccbs_end(); ++it)
        r.shape.holes.push_back(ring_of(*it));
      sec.regions.push_back(std::move(r));
    }
    out.sections.push_back(std::move(sec));
  }
  if (!tk.at_end()) tk.fail("unexpected data after the last plane", {}, "wrong plane count?");
  used.erase(0);
  std::size_t i = 0;
  for (Label l : used) out.labels.push_back({l, "label " + std::to_string(l), internal::label_color(i++)});
  if (notes) {
    if (worst_dev > 0) {  // vertices exactly on their planes: nothing moved, nothing to say
      char buf[160];
      std::snprintf(buf, sizeof buf, "%s: projected vertices onto their planes; largest deviation %.3g mm (%s)",
                    path.c_str(), worst_dev, worst_plane.c_str());
      notes->messages.push_back(buf);
    }
    if (minus_d_planes)
      notes->messages.push_back(path + ": " + std::to_string(minus_d_planes) +
                                " plane(s) satisfy a x + b y + c z = d (not + d = 0); read that way");
    if (skipped_same)
      notes->messages.push_back(path + ": ignored " + std::to_string(skipped_same) +
                                " edge(s) with the same label on both sides");
    if (skipped_zero)
      notes->messages.push_back(path + ": ignored " + std::to_string(skipped_zero) +
                                " zero-length edge(s)");
  }
  return out;
}

}  // namespace xsect::sections
