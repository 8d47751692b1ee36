// xsect::eval interpolation check: input contour edges are covered by mesh edges.
// 2D side classification uses exact predicates on the input doubles (CGAL Epick); the 3D
// "lies on" test uses a tolerance of 1e-9 x the data's bounding-box diagonal, because the
// mesh was rounded to doubles after exact welding (docs/output.md).
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <set>
#include <unordered_map>

#include "validate_internal.h"
#include "xsect/meshing/contour_tolerance.h"

namespace xsect::eval::detail {

namespace {

using K2 = CGAL::Exact_predicates_inexact_constructions_kernel;
using P2 = K2::Point_2;

struct Edge2 {
  Point2 p, q;
  int region = -1;  ///< -1: a known-region boundary edge
  int index = 0;    ///< edge index within its region (outer ring first, then holes)
  sections::Label label = 0;
};

void ring_edges(const Ring2& r, int region, sections::Label label, int& index,
                std::vector<Edge2>& out) {
  for (std::size_t i = 0, n = r.size(); i < n; ++i)
    out.push_back({r[i], r[(i + 1) % n], region, index++, label});
}

/// True when segments e and f are collinear and overlap in more than a point (exact).
bool collinear_overlap(const Edge2& e, const Edge2& f) {
  const P2 a(e.p.x, e.p.y), b(e.q.x, e.q.y), c(f.p.x, f.p.y), d(f.q.x, f.q.y);
  if (a == b || c == d) return false;
  if (CGAL::orientation(a, b, c) != CGAL::COLLINEAR || CGAL::orientation(a, b, d) != CGAL::COLLINEAR)
    return false;
  // Project on the dominant axis of ab; overlap of [a,b] and [c,d] with positive length.
  const bool use_x = CGAL::compare(a.x(), b.x()) != CGAL::EQUAL;
  auto key = [&](const P2& p) { return use_x ? p.x() : p.y(); };
  const double lo1 = std::min(key(a), key(b)), hi1 = std::max(key(a), key(b));
  const double lo2 = std::min(key(c), key(d)), hi2 = std::max(key(c), key(d));
  return std::min(hi1, hi2) > std::max(lo1, lo2);
}

bool boxes_overlap(const Edge2& e, const Edge2& f) {
  return std::max(e.p.x, e.q.x) >= std::min(f.p.x, f.q.x) && std::max(f.p.x, f.q.x) >= std::min(e.p.x, e.q.x) &&
         std::max(e.p.y, e.q.y) >= std::min(f.p.y, f.q.y) && std::max(f.p.y, f.q.y) >= std::min(e.p.y, e.q.y);
}

/// Mesh vertices hashed on a grid of cell 2·tol: a query within tol looks at 27 cells.
class VertexGrid {
 public:
  VertexGrid(const std::vector<Point3>& v, double tol) : v_(v), tol_(tol), cell_(2 * tol) {
    for (std::size_t i = 0; i < v.size(); ++i) cells_[key(cell_of(v[i]))].push_back(static_cast<std::int32_t>(i));
  }
  /// Every vertex within tol of p.
  std::vector<std::int32_t> all(const Point3& p) const {
    const auto c = cell_of(p);
    std::vector<std::int32_t> out;
    for (int dx = -1; dx <= 1; ++dx)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dz = -1; dz <= 1; ++dz) {
          auto it = cells_.find(key({c[0] + dx, c[1] + dy, c[2] + dz}));
          if (it == cells_.end()) continue;
          for (std::int32_t i : it->second)
            if (norm(v_[i] - p) <= tol_) out.push_back(i);
        }
    return out;
  }
  /// Nearest vertex within tol of p, or -1.
  std::int32_t find(const Point3& p) const {
    const auto c = cell_of(p);
    std::int32_t best = -1;
    double best_d = tol_;
    for (int dx = -1; dx <= 1; ++dx)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dz = -1; dz <= 1; ++dz) {
          auto it = cells_.find(key({c[0] + dx, c[1] + dy, c[2] + dz}));
          if (it == cells_.end()) continue;
          for (std::int32_t i : it->second) {
            const double d = norm(v_[i] - p);
            if (d <= best_d) { best_d = d; best = i; }
          }
        }
    return best;
  }

 private:
  std::array<std::int64_t, 3> cell_of(const Point3& p) const {
    return {static_cast<std::int64_t>(std::floor(p.x / cell_)), static_cast<std::int64_t>(std::floor(p.y / cell_)),
            static_cast<std::int64_t>(std::floor(p.z / cell_))};
  }
  static std::uint64_t key(const std::array<std::int64_t, 3>& c) {
    std::uint64_t h = 1469598103934665603ull;
    for (auto x : c) h = (h ^ static_cast<std::uint64_t>(x)) * 1099511628211ull;
    return h;
  }
  const std::vector<Point3>& v_;
  double tol_, cell_;
  std::unordered_map<std::uint64_t, std::vector<std::int32_t>> cells_;
};

std::string fmt(const Point3& p) {
  char b[96];
  std::snprintf(b, sizeof b, "(%.6g, %.6g, %.6g)", p.x, p.y, p.z);
  return b;
}

}  // namespace

void check_interpolation(const meshing::InterfaceMesh& m, const sections::SectionSet& secs,
                         IssueSink& sink) {
  // Tolerance for "lies on": 1e-9 of the diagonal of all mesh and contour points.
  const std::optional<double> diag = meshing::contour_bbox_diagonal(m, secs);
  if (!diag) return;  // nothing at all
  const double tol = std::max(meshing::kContourMatchRelative * *diag, 1e-300);

  const VertexGrid grid(m.vertices, tol);
  std::vector<std::vector<std::int32_t>> adj(m.vertices.size());
  for (const auto& t : m.triangles)
    for (int k = 0; k < 3; ++k) {
      adj[t[k]].push_back(t[(k + 1) % 3]);
      adj[t[(k + 1) % 3]].push_back(t[k]);
    }
  for (auto& a : adj) {
    std::sort(a.begin(), a.end());
    a.erase(std::unique(a.begin(), a.end()), a.end());
  }

  for (const auto& s : secs.sections) {
    std::vector<Edge2> edges, known;
    for (std::size_t r = 0; r < s.regions.size(); ++r) {
      int index = 0;
      ring_edges(s.regions[r].shape.outer, static_cast<int>(r), s.regions[r].label, index, edges);
      for (const auto& h : s.regions[r].shape.holes)
        ring_edges(h, static_cast<int>(r), s.regions[r].label, index, edges);
    }
    if (s.known)
      for (const auto& k : *s.known) {
        int index = 0;
        ring_edges(k.outer, -1, 0, index, known);
        for (const auto& h : k.holes) ring_edges(h, -1, 0, index, known);
      }
    // Fast path: a neighbour sharing the edge with identical endpoints.
    std::map<std::array<double, 4>, std::vector<std::size_t>> by_ends;
    auto ends = [](const Edge2& e) {
      std::array<double, 4> a{e.p.x, e.p.y, e.q.x, e.q.y}, b{e.q.x, e.q.y, e.p.x, e.p.y};
      return std::min(a, b);
    };
    for (std::size_t i = 0; i < edges.size(); ++i) by_ends[ends(edges[i])].push_back(i);

    for (std::size_t i = 0; i < edges.size(); ++i) {
      const Edge2& e = edges[i];
      if (e.p == e.q) continue;
      bool on_known_boundary = false;
      for (const Edge2& k : known)
        if (boxes_overlap(e, k) && collinear_overlap(e, k)) { on_known_boundary = true; break; }
      if (on_known_boundary) continue;  // one side is unknown: no interface required
      std::set<sections::Label> other;
      for (std::size_t j : by_ends[ends(e)])
        if (edges[j].region != e.region) other.insert(edges[j].label);
      if (other.empty())
        for (std::size_t j = 0; j < edges.size(); ++j)
          if (edges[j].region != e.region && boxes_overlap(e, edges[j]) && collinear_overlap(e, edges[j]))
            other.insert(edges[j].label);
      if (other.empty()) other.insert(0);  // known area no region covers is label 0
      if (other.size() == 1 && *other.begin() == e.label) continue;  // same label both sides

      const std::string where = "section '" + s.id + "' region " + std::to_string(e.region) +
                                " edge " + std::to_string(e.index);
      const Point3 P = s.to_world(e.p), Q = s.to_world(e.q);
      const std::int32_t vp = grid.find(P), vq = grid.find(Q);
      if (vp < 0 || vq < 0) {
        sink.add("interpolation", "section '" + s.id + "'", where,
                 "contour vertex " + fmt(vp < 0 ? P : Q) + " is not a mesh vertex (tolerance " +
                     std::to_string(tol) + " mm)");
        continue;
      }
      // Search over mesh vertices on the segment, moving forward along mesh edges, from
      // every mesh vertex at P (`vp`, `vq` are just the nearest of the vertices there).
      const meshing::ContourWalk walk = meshing::walk_contour_edge(
          P, Q, tol, grid.all(P), vq, [&](std::int32_t v) { return m.vertices[std::size_t(v)]; },
          [&](std::int32_t v, std::vector<std::int32_t>& out) {
            out.insert(out.end(), adj[std::size_t(v)].begin(), adj[std::size_t(v)].end());
          });
      const bool covered = vp == vq || walk.covered;
      const double len = norm(Q - P), reached = walk.reached;
      if (!covered) {
        const auto other_label = *std::find_if(other.begin(), other.end(),
                                               [&](sections::Label l) { return l != e.label; });
        char buf[64];
        std::snprintf(buf, sizeof buf, "%.3g", reached / len);
        sink.add("interpolation", "section '" + s.id + "'", where,
                 "contour edge " + fmt(P) + "-" + fmt(Q) + " between labels " +
                     std::to_string(e.label) + " and " + std::to_string(other_label) +
                     " is not covered by mesh edges (covered up to t = " + buf + ")");
      }
    }
  }
}

}  // namespace xsect::eval::detail
