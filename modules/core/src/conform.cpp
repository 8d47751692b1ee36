// Conforming, welded, triangulated interface mesh (internal/conform_mesh.h).
#include <CGAL/Delaunay_triangulation_2.h>
#include <CGAL/Triangulation_vertex_base_with_info_2.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>

#include "internal/conform_mesh.h"
#include "internal/diagram_parallel.h"
#include "xsect/common/errors.h"

namespace xsect::core::internal {
namespace {

using Vb = CGAL::Triangulation_vertex_base_with_info_2<int, K>;
using Tds = CGAL::Triangulation_data_structure_2<Vb>;
using Delaunay = CGAL::Delaunay_triangulation_2<K, Tds>;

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

meshing::InterfaceMesh conform_mesh(const std::vector<InterfaceRegion>& regions,
                                    const PlaneTable& planes, int threads,
                                    const Progress& progress) {
  // 1. Weld on exact coordinates.
  std::map<K::Point_3, int, K::Less_xyz_3> index;
  std::vector<K::Point_3> pts;
  std::vector<std::vector<int>> loops(regions.size());
  for (std::size_t r = 0; r < regions.size(); ++r)
    for (const auto& p : regions[r].loop) {
      auto [it, fresh] = index.emplace(p, static_cast<int>(pts.size()));
      if (fresh) pts.push_back(p);
      loops[r].push_back(it->second);
    }
  index.clear();
  progress("conform", 0.1);
  meshing::InterfaceMesh m;
  if (pts.empty()) {
    progress("conform", 1.0);
    return m;
  }

  // 2. T-junctions: vertices strictly inside region edges.
  std::vector<std::array<double, 3>> approx(pts.size());
  double lo[3] = {HUGE_VAL, HUGE_VAL, HUGE_VAL}, hi[3] = {-HUGE_VAL, -HUGE_VAL, -HUGE_VAL};
  for (std::size_t i = 0; i < pts.size(); ++i) {
    approx[i] = {CGAL::to_double(pts[i].x()), CGAL::to_double(pts[i].y()),
                 CGAL::to_double(pts[i].z())};
    for (int a = 0; a < 3; ++a) {
      lo[a] = std::min(lo[a], approx[i][a]);
      hi[a] = std::max(hi[a], approx[i][a]);
    }
  }
  Grid g;
  const int per_axis = std::clamp(static_cast<int>(std::cbrt(double(pts.size()))), 1, 128);
  double extent = 0;
  for (int a = 0; a < 3; ++a) extent = std::max(extent, hi[a] - lo[a]);
  const double pad = 1e-9 * (extent + 1.0);
  for (int a = 0; a < 3; ++a) {
    g.lo[a] = lo[a];
    g.n[a] = per_axis;
    g.cell[a] = std::max((hi[a] - lo[a]) / per_axis, pad);
  }
  g.bins.resize(std::size_t(g.n[0]) * g.n[1] * g.n[2]);
  for (std::size_t i = 0; i < pts.size(); ++i)
    g.bins[(g.coord(approx[i][2], 2) * g.n[1] + g.coord(approx[i][1], 1)) * g.n[0] +
           g.coord(approx[i][0], 0)]
        .push_back(static_cast<int>(i));

  std::vector<std::vector<int>> full(regions.size());
  parallel_for(regions.size(), threads, [&](std::size_t r) {
    const auto& l = loops[r];
    auto& f = full[r];
    for (std::size_t k = 0; k < l.size(); ++k) {
      const int a = l[k], b = l[(k + 1) % l.size()];
      f.push_back(a);
      int i0[3], i1[3];
      for (int ax = 0; ax < 3; ++ax) {
        i0[ax] = g.coord(std::min(approx[a][ax], approx[b][ax]) - pad, ax);
        i1[ax] = g.coord(std::max(approx[a][ax], approx[b][ax]) + pad, ax);
      }
      // Approximate distance filter, then the exact test.
      const double d[3] = {approx[b][0] - approx[a][0], approx[b][1] - approx[a][1],
                           approx[b][2] - approx[a][2]};
      const double len2 = d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
      std::vector<int> on;
      for (int z = i0[2]; z <= i1[2]; ++z)
        for (int y = i0[1]; y <= i1[1]; ++y)
          for (int x = i0[0]; x <= i1[0]; ++x)
            for (int p : g.bin(x, y, z)) {
              if (p == a || p == b) continue;
              const double w[3] = {approx[p][0] - approx[a][0], approx[p][1] - approx[a][1],
                                   approx[p][2] - approx[a][2]};
              const double c[3] = {d[1] * w[2] - d[2] * w[1], d[2] * w[0] - d[0] * w[2],
                                   d[0] * w[1] - d[1] * w[0]};
              const double c2 = c[0] * c[0] + c[1] * c[1] + c[2] * c[2];
              if (c2 > len2 * 1e4 * pad * pad) continue;  // clearly off the line
              if (CGAL::collinear(pts[a], pts[b], pts[p]) &&
                  CGAL::collinear_are_strictly_ordered_along_line(pts[a], pts[p], pts[b]))
                on.push_back(p);
            }
      std::sort(on.begin(), on.end(), [&](int p, int q) {
        return CGAL::has_smaller_distance_to_point(pts[a], pts[p], pts[q]);
      });
      f.insert(f.end(), on.begin(), on.end());
    }
  });
  progress("conform", 0.4);

  // 3. Triangulate each region.
  std::vector<std::vector<meshing::Tri>> tris(regions.size());
  parallel_for(regions.size(), threads, [&](std::size_t r) {
    const auto& f = full[r];
    const K::Plane_3& pl = planes.oriented(regions[r].plane);
    const FT n[3] = {pl.a(), pl.b(), pl.c()};
    int drop = 0;
    for (int ax = 1; ax < 3; ++ax)
      if (CGAL::compare(CGAL::abs(n[ax]), CGAL::abs(n[drop])) == CGAL::LARGER) drop = ax;
    const bool ccw = CGAL::is_positive(n[drop]);
    auto add = [&](int i, int j, int k) {
      tris[r].push_back(ccw ? meshing::Tri{i, j, k} : meshing::Tri{i, k, j});
    };
    if (f.size() == 3) {
      tris[r].push_back({f[0], f[1], f[2]});
      return;
    }
    std::vector<std::pair<K::Point_2, int>> in;
    in.reserve(f.size());
    for (int v : f) {
      const K::Point_3& p = pts[v];
      if (drop == 0) in.emplace_back(K::Point_2(p.y(), p.z()), v);
      else if (drop == 1) in.emplace_back(K::Point_2(p.z(), p.x()), v);
      else in.emplace_back(K::Point_2(p.x(), p.y()), v);
    }
    Delaunay dt(in.begin(), in.end());
    XSECT_CHECK(dt.number_of_vertices() == f.size(), "region vertices coincide in projection");
    for (auto fh = dt.finite_faces_begin(); fh != dt.finite_faces_end(); ++fh)
      add(fh->vertex(0)->info(), fh->vertex(1)->info(), fh->vertex(2)->info());
  });
  progress("conform", 0.8);

  // 4. Doubles, only now.
  m.vertices.resize(pts.size());
  parallel_for(pts.size(), threads, [&](std::size_t i) {
    const K::Point_3& p = pts[i];
    m.vertices[i] = {CGAL::to_double(p.x().exact()), CGAL::to_double(p.y().exact()),
                     CGAL::to_double(p.z().exact())};
  });
  // Rounding to double: distinct exact vertices closer than a few units in the last place
  // (sub-ulp features of the exact complex, e.g. an input vertex 1e-16 off a bisector) are
  // merged, and the triangles that collapse are dropped (edge collapses: the surfaces stay
  // closed). This is the only non-exact step; it never decides a predicate of the
  // construction, it only picks one double per cluster of unrepresentably close vertices.
  std::vector<int> rep(pts.size());
  {
    double mag = 0;
    for (const auto& p : m.vertices)
      mag = std::max({mag, std::abs(p.x), std::abs(p.y), std::abs(p.z)});
    const double delta = 16 * std::numeric_limits<double>::epsilon() * (mag + extent);
    std::vector<int> parent(pts.size());
    for (std::size_t i = 0; i < pts.size(); ++i) parent[i] = static_cast<int>(i);
    auto find = [&](int i) {
      while (parent[i] != i) i = parent[i] = parent[parent[i]];
      return i;
    };
    auto key = [&](const Point3& p, int dx, int dy, int dz) {
      return std::array<long long, 3>{static_cast<long long>(std::floor(p.x / delta)) + dx,
                                      static_cast<long long>(std::floor(p.y / delta)) + dy,
                                      static_cast<long long>(std::floor(p.z / delta)) + dz};
    };
    std::map<std::array<long long, 3>, std::vector<int>> cells;
    for (std::size_t i = 0; i < pts.size(); ++i) cells[key(m.vertices[i], 0, 0, 0)].push_back(int(i));
    for (std::size_t i = 0; i < pts.size(); ++i)
      for (int dx = -1; dx <= 1; ++dx)
        for (int dy = -1; dy <= 1; ++dy)
          for (int dz = -1; dz <= 1; ++dz) {
            auto it = cells.find(key(m.vertices[i], dx, dy, dz));
            if (it == cells.end()) continue;
            for (int j : it->second) {
              if (j == int(i)) continue;
              const Point3 d = m.vertices[j] - m.vertices[i];
              if (std::abs(d.x) <= delta && std::abs(d.y) <= delta && std::abs(d.z) <= delta) {
                const int a = find(int(i)), b = find(j);
                if (a != b) parent[std::max(a, b)] = std::min(a, b);
              }
            }
          }
    std::vector<int> slot(pts.size(), -1);
    std::vector<Point3> kept;
    for (std::size_t i = 0; i < pts.size(); ++i) {
      const int root = find(int(i));
      if (slot[root] < 0) {
        slot[root] = static_cast<int>(kept.size());
        kept.push_back(m.vertices[root]);
      }
      rep[i] = slot[root];
    }
    m.vertices = std::move(kept);
  }
  for (std::size_t r = 0; r < regions.size(); ++r)
    for (meshing::Tri t : tris[r]) {
      for (auto& v : t) v = rep[v];
      if (t[0] == t[1] || t[1] == t[2] || t[0] == t[2]) continue;
      m.triangles.push_back(t);
      m.label_front.push_back(regions[r].front);
      m.label_back.push_back(regions[r].back);
      m.owner.push_back(regions[r].owner);
    }
  progress("conform", 1.0);
  return m;
}

}  // namespace xsect::core::internal
