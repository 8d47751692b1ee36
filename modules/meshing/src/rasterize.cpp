// rasterize_labels: scanline ray casting of the per-label closed surfaces with exact
// predicates (CGAL Epick, filtered) under a symbolic perturbation (voxel_grid.h). Moved here
// from xsect::eval so that fairing can rasterise the exact partition too.
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>

#include <algorithm>
#include <chrono>
#include <cmath>

#include "xsect/common/errors.h"
#include "xsect/meshing/voxel_grid.h"

namespace xsect::meshing {
namespace {

using K = CGAL::Exact_predicates_inexact_constructions_kernel;

/// Inverse of direction·diag(spacing), by cofactors (doubles; the grid is checked to be
/// orthonormal, so this is well conditioned).
std::array<std::array<double, 3>, 3> index_map(const VoxelGrid& g) {
  double m[3][3];
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) m[r][c] = g.direction[r][c] * g.spacing[c];
  const double det = m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1]) -
                     m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0]) +
                     m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0]);
  XSECT_CHECK(det != 0 && std::isfinite(det), "singular grid matrix after check_voxel_grid");
  std::array<std::array<double, 3>, 3> inv{};
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) {
      // cofactor of m[c][r]
      const int r1 = (c + 1) % 3, r2 = (c + 2) % 3, c1 = (r + 1) % 3, c2 = (r + 2) % 3;
      inv[r][c] = (m[r1][c1] * m[r2][c2] - m[r1][c2] * m[r2][c1]) / det;
    }
  return inv;
}

/// Sign of the ε-perturbed orientation of (a, b, p + (ε, ε²)) in the (y, z) projection when
/// the unperturbed one is 0: leading term -(b.z - a.z)·ε, then (b.y - a.y)·ε².
CGAL::Orientation tie_break(const K::Point_2& a, const K::Point_2& b) {
  if (a.y() != b.y()) return a.y() > b.y() ? CGAL::POSITIVE : CGAL::NEGATIVE;
  XSECT_CHECK(a.x() != b.x(), "tie break on a degenerate projected edge");
  return b.x() > a.x() ? CGAL::POSITIVE : CGAL::NEGATIVE;
}

struct Crossing {
  std::int64_t row;    ///< j + ny·k
  std::int32_t first;  ///< first voxel index i past the crossing, < nx
  std::int32_t label_index;
  std::int32_t delta;  ///< winding change for centres past the crossing (-1 exit, +1 entry)
  bool operator<(const Crossing& o) const {
    return row != o.row ? row < o.row : first < o.first;
  }
};

}  // namespace

std::vector<std::int32_t> rasterize_labels(const InterfaceMesh& m, const VoxelGrid& g,
                                           RasterizeStats* stats) {
  const auto t0 = std::chrono::steady_clock::now();
  check_voxel_grid(g, "grid");
  const int nx = g.size[0], ny = g.size[1], nz = g.size[2];
  const auto inv = index_map(g);

  // The mesh in continuous index space: one rounding per coordinate, identical for every
  // use of a vertex, so shared vertices stay shared and the surfaces stay closed.
  InterfaceMesh mi = m;
  for (Point3& p : mi.vertices) {
    const Point3 d = p - g.origin;
    p = {inv[0][0] * d.x + inv[0][1] * d.y + inv[0][2] * d.z,
         inv[1][0] * d.x + inv[1][1] * d.y + inv[1][2] * d.z,
         inv[2][0] * d.x + inv[2][1] * d.y + inv[2][2] * d.z};
  }

  const std::vector<Label> labels = labels_in(mi);
  RasterizeStats st;
  std::vector<Crossing> crossings;
  const auto orient2 = K().orientation_2_object();
  const auto orient3 = K().orientation_3_object();

  for (std::size_t li = 0; li < labels.size(); ++li) {
    const LabelSurface s = extract_label_surface(mi, labels[li]);
    ++st.surfaces;
    for (const Tri& t : s.triangles) {
      const Point3& a = s.vertices[t[0]];
      const Point3& b = s.vertices[t[1]];
      const Point3& c = s.vertices[t[2]];
      // (y, z) projection, as K::Point_2 (x := y, y := z).
      const K::Point_2 a2(a.y, a.z), b2(b.y, b.z), c2(c.y, c.z);
      const CGAL::Orientation o = orient2(a2, b2, c2);
      if (o == CGAL::COLLINEAR) continue;  // seen edge-on: never hit under the perturbation
      const double ylo = std::min({a.y, b.y, c.y}), yhi = std::max({a.y, b.y, c.y});
      const double zlo = std::min({a.z, b.z, c.z}), zhi = std::max({a.z, b.z, c.z});
      if (yhi < 0 || zhi < 0 || ylo > ny - 1 || zlo > nz - 1) continue;
      // Rows inside the bounding box (clamped before converting, so no overflow).
      const int j0 = ylo <= 0 ? 0 : int(std::ceil(ylo));
      const int j1 = yhi >= ny - 1 ? ny - 1 : int(std::floor(yhi));
      const int k0 = zlo <= 0 ? 0 : int(std::ceil(zlo));
      const int k1 = zhi >= nz - 1 ? nz - 1 : int(std::floor(zhi));
      const K::Point_3 a3(a.x, a.y, a.z), b3(b.x, b.y, b.z), c3(c.x, c.y, c.z);
      const Vector3 n = cross(b - a, c - a);
      for (int k = k0; k <= k1; ++k)
        for (int j = j0; j <= j1; ++j) {
          const K::Point_2 p(j, k);
          bool hit = true;
          const K::Point_2* e[3][2] = {{&a2, &b2}, {&b2, &c2}, {&c2, &a2}};
          for (auto& ed : e) {
            CGAL::Orientation so = orient2(*ed[0], *ed[1], p);
            if (so == CGAL::COLLINEAR) so = tie_break(*ed[0], *ed[1]);
            if (so != o) {
              hit = false;
              break;
            }
          }
          if (!hit) continue;
          ++st.crossings;
          // Centre i is past the crossing iff orient3d(a, b, c, (i, j, k)) == o (the sign of
          // n·(V - a) equals the sign of n.x); on the plane counts as before (x - δ).
          auto past = [&](int i) { return orient3(a3, b3, c3, K::Point_3(i, j, k)) == o; };
          const double xc = a.x - (n.y * (j - a.y) + n.z * (k - a.z)) / n.x;
          int i = 0;
          if (std::isnan(xc) || xc <= 0) i = 0;
          else if (xc >= nx) i = nx;
          else i = int(std::ceil(xc));
          while (i > 0 && past(i - 1)) --i;
          while (i < nx && !past(i)) ++i;
          if (i == nx) continue;  // no centre of this row past it
          // Entering the label (normal points to -x, o negative) adds 1 past the crossing.
          crossings.push_back({std::int64_t(j) + std::int64_t(ny) * k, i, std::int32_t(li),
                               o == CGAL::POSITIVE ? -1 : 1});
        }
    }
  }

  std::sort(crossings.begin(), crossings.end());
  std::vector<std::int32_t> out(g.voxel_count(), 0);
  std::vector<int> winding(labels.size(), 0);
  std::vector<std::int32_t> active;  // label indices with winding != 0
  for (std::size_t e = 0; e < crossings.size();) {
    const std::int64_t row = crossings[e].row;
    const std::size_t base = std::size_t(row) * std::size_t(nx);
    active.clear();
    for (; e < crossings.size() && crossings[e].row == row;) {
      const int from = crossings[e].first;
      for (; e < crossings.size() && crossings[e].row == row && crossings[e].first == from; ++e) {
        const std::int32_t li = crossings[e].label_index;
        const int before = winding[li];
        winding[li] += crossings[e].delta;
        if (before == 0) active.push_back(li);
        if (winding[li] == 0) active.erase(std::find(active.begin(), active.end(), li));
      }
      const int to = (e < crossings.size() && crossings[e].row == row) ? crossings[e].first : nx;
      if (active.empty() || to == from) continue;
      const std::int32_t li = *std::min_element(active.begin(), active.end());
      const std::size_t len = std::size_t(to - from);
      if (active.size() > 1) st.overlap_voxels += len;
      for (std::int32_t a : active)
        if (winding[a] != 1) {
          st.bad_winding_voxels += len;
          break;
        }
      std::fill(out.begin() + base + from, out.begin() + base + to, labels[li]);
    }
    for (std::int32_t a : active) winding[a] = 0;
  }
  st.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (stats) *stats = st;
  return out;
}

}  // namespace xsect::meshing
