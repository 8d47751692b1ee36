// xsect slice: sampling a label volume (nearest neighbour) or closed labelled meshes
// (watertight row crossing parity) at frame pixel centres. No ITK, no CGAL here.
#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <sstream>

#include "xsect/common/errors.h"
#include "xsect/ingest/slice.h"

namespace xsect::ingest {
namespace {

/// Known mask of a frame: empty if every pixel is known (no fan), else the fan.
std::vector<std::uint8_t> fan_mask(const FramePose& f) {
  if (!f.fan) return {};
  const auto& fan = *f.fan;
  std::vector<std::uint8_t> m(std::size_t(f.width) * f.height, 0);
  const double cmin = std::cos(fan.half_angle_rad);
  for (int r = 0; r < f.height; ++r)
    for (int c = 0; c < f.width; ++c) {
      const double dx = c - fan.apex_px.x, dy = r - fan.apex_px.y;
      const double rad = std::hypot(dx, dy);
      if (rad < fan.r_min_px || rad > fan.r_max_px || rad == 0) continue;
      if ((dx * fan.dir.x + dy * fan.dir.y) / rad >= cmin) m[std::size_t(r) * f.width + c] = 1;
    }
  return m;
}

/// 3x3 inverse (rows); throws if singular.
std::array<std::array<double, 3>, 3> inverse3(const std::array<std::array<double, 3>, 3>& a,
                                              const std::string& file) {
  const double det = a[0][0] * (a[1][1] * a[2][2] - a[1][2] * a[2][1]) -
                     a[0][1] * (a[1][0] * a[2][2] - a[1][2] * a[2][0]) +
                     a[0][2] * (a[1][0] * a[2][1] - a[1][1] * a[2][0]);
  if (!(std::abs(det) > 0) || !std::isfinite(det))
    throw InputError(file, std::nullopt, "direction", "direction·spacing matrix is singular");
  std::array<std::array<double, 3>, 3> r;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) {
      const int i1 = (j + 1) % 3, i2 = (j + 2) % 3, j1 = (i + 1) % 3, j2 = (i + 2) % 3;
      r[i][j] = (a[i1][j1] * a[i2][j2] - a[i1][j2] * a[i2][j1]) / det;
    }
  return r;
}

}  // namespace

Box3 volume_bounds(const LabelVolume& vol) {
  Box3 b{{1e300, 1e300, 1e300}, {-1e300, -1e300, -1e300}};
  for (int q = 0; q < 8; ++q) {
    const Point3 p = vol.index_to_world((q & 1) ? vol.size[0] - 0.5 : -0.5, (q & 2) ? vol.size[1] - 0.5 : -0.5,
                                        (q & 4) ? vol.size[2] - 0.5 : -0.5);
    b.min = {std::min(b.min.x, p.x), std::min(b.min.y, p.y), std::min(b.min.z, p.z)};
    b.max = {std::max(b.max.x, p.x), std::max(b.max.y, p.y), std::max(b.max.z, p.z)};
  }
  return b;
}

double volume_min_spacing(const LabelVolume& vol) {
  return *std::min_element(vol.spacing.begin(), vol.spacing.end());
}

LabelImage2D sample_volume(const LabelVolume& vol, const FramePose& f, const std::string& source_name) {
  // world = origin + D·S·index  ->  index = (D·S)^-1 (world - origin)
  std::array<std::array<double, 3>, 3> ds;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) ds[r][c] = vol.direction[r][c] * vol.spacing[c];
  const auto inv = inverse3(ds, source_name);
  auto to_index = [&](const Vector3& w) {
    return std::array<double, 3>{inv[0][0] * w.x + inv[0][1] * w.y + inv[0][2] * w.z,
                                 inv[1][0] * w.x + inv[1][1] * w.y + inv[1][2] * w.z,
                                 inv[2][0] * w.x + inv[2][1] * w.y + inv[2][2] * w.z};
  };
  LabelImage2D img;
  img.width = f.width, img.height = f.height;
  img.labels.assign(std::size_t(f.width) * f.height, 0);
  img.known = fan_mask(f);
  if (img.known.empty()) img.known.assign(img.labels.size(), 1);
  for (int r = 0; r < f.height; ++r)
    for (int c = 0; c < f.width; ++c) {
      const std::size_t k = std::size_t(r) * f.width + c;
      if (!img.known[k]) continue;
      const auto x = to_index(f.pixel_to_world(c, r) - vol.origin);
      int idx[3];
      bool inside = true;
      for (int a = 0; a < 3; ++a) {
        const double rx = std::round(x[a]);
        if (!(rx >= 0 && rx < vol.size[a])) { inside = false; break; }
        idx[a] = int(rx);
      }
      if (!inside) { img.known[k] = 0; continue; }
      const std::int32_t v = vol.at(idx[0], idx[1], idx[2]);
      if (v < 0)
        throw InputError(source_name, std::nullopt, "voxel",
                         "negative label " + std::to_string(v) + " at voxel (" + std::to_string(idx[0]) + ", " +
                             std::to_string(idx[1]) + ", " + std::to_string(idx[2]) + ")");
      img.labels[k] = v;
    }
  return img;
}

Box3 meshes_bounds(const std::vector<LabelledMesh>& meshes) {
  Box3 b{{1e300, 1e300, 1e300}, {-1e300, -1e300, -1e300}};
  bool any = false;
  for (const auto& m : meshes)
    for (const Point3& p : m.vertices) {
      any = true;
      b.min = {std::min(b.min.x, p.x), std::min(b.min.y, p.y), std::min(b.min.z, p.z)};
      b.max = {std::max(b.max.x, p.x), std::max(b.max.y, p.y), std::max(b.max.z, p.z)};
    }
  if (!any) throw InputError("", std::nullopt, "source", "the meshes have no vertex");
  return b;
}

void check_closed_mesh(const LabelledMesh& m) {
  std::map<std::pair<int, int>, int> uses;
  const int nv = int(m.vertices.size());
  for (std::size_t t = 0; t < m.triangles.size(); ++t) {
    const auto& tri = m.triangles[t];
    for (int e = 0; e < 3; ++e) {
      const int a = tri[e], b = tri[(e + 1) % 3];
      if (a < 0 || a >= nv || b < 0 || b >= nv)
        throw InputError(m.name, std::nullopt, "triangles", "triangle " + std::to_string(t) + " has a vertex index out of range");
      ++uses[{std::min(a, b), std::max(a, b)}];
    }
  }
  for (const auto& [e, n] : uses)
    if (n % 2) {
      const Point3& p = m.vertices[e.first];
      std::ostringstream s;
      s << "mesh is not closed: edge between vertices " << e.first << " (" << p.x << ", " << p.y << ", " << p.z
        << ") and " << e.second << " is used by " << n << " triangle(s)";
      throw InputError(m.name, std::nullopt, "triangles", s.str(), "pass closed (watertight) surfaces");
    }
}

LabelImage2D sample_meshes(const std::vector<LabelledMesh>& meshes, const FramePose& f) {
  LabelImage2D img;
  img.width = f.width, img.height = f.height;
  img.labels.assign(std::size_t(f.width) * f.height, 0);
  img.known = fan_mask(f);
  const Vector3 cs = f.col_step, rs = f.row_step;
  const Vector3 n = cross(cs, rs);
  const double rs2 = dot(rs, rs);
  std::vector<double> ts;
  for (const LabelledMesh& m : meshes) {
    check_closed_mesh(m);
    // Vertices in frame coordinates: signed height above the plane and row coordinate.
    const std::size_t nv = m.vertices.size();
    std::vector<double> hgt(nv), row(nv);
    for (std::size_t i = 0; i < nv; ++i) {
      const Vector3 d = m.vertices[i] - f.origin;
      hgt[i] = dot(d, n);
      row[i] = dot(d, rs) / rs2;
    }
    // Bucket the triangles that may cross the plane by the rows they may reach.
    std::vector<std::vector<int>> by_row(std::size_t(f.height));
    for (std::size_t t = 0; t < m.triangles.size(); ++t) {
      const auto& tr = m.triangles[t];
      const double h0 = hgt[tr[0]], h1 = hgt[tr[1]], h2 = hgt[tr[2]];
      if ((h0 > 0 && h1 > 0 && h2 > 0) || (h0 < 0 && h1 < 0 && h2 < 0)) continue;
      const double lo = std::min({row[tr[0]], row[tr[1]], row[tr[2]]});
      const double hi = std::max({row[tr[0]], row[tr[1]], row[tr[2]]});
      const int r0 = std::max(0, int(std::floor(lo)) - 1), r1 = std::min(f.height - 1, int(std::ceil(hi)) + 1);
      for (int r = r0; r <= r1; ++r) by_row[std::size_t(r)].push_back(int(t));
    }
    for (int r = 0; r < f.height; ++r) {
      const auto& cand = by_row[std::size_t(r)];
      if (cand.empty()) continue;
      const Point3 P = f.origin + double(r) * rs;
      // Side of the row line (P, direction cs) w.r.t. the undirected edge {a, b}: the sign
      // of the Plücker product, evaluated in canonical order (a < b) so both triangles of an
      // edge see the same value. A zero (the line meets the edge) is broken by simulation of
      // simplicity: the line is shifted by eps*rs + eps^2*n, which changes the product by
      // -dot(shift, (B - A) x cs); a single shift for all edges keeps the signs those of one
      // real line, so a row through an edge or a vertex crosses each sheet exactly once.
      auto side = [&](int a, int b) {
        const bool swap = a > b;
        if (swap) std::swap(a, b);
        const Point3 &A = m.vertices[std::size_t(a)], &B = m.vertices[std::size_t(b)];
        double s = dot(cs, cross(A - P, B - P));
        if (s == 0) {
          const Vector3 e = cross(B - A, cs);
          s = -dot(rs, e);
          if (s == 0) s = -dot(n, e);  // still 0: the edge lies on the row (limitation)
        }
        const int sg = s >= 0 ? 1 : -1;
        return swap ? -sg : sg;
      };
      ts.clear();
      for (int t : cand) {
        const auto& tr = m.triangles[std::size_t(t)];
        const int s0 = side(tr[0], tr[1]), s1 = side(tr[1], tr[2]), s2 = side(tr[2], tr[0]);
        if (s0 != s1 || s1 != s2) continue;
        const Point3 &A = m.vertices[tr[0]], &B = m.vertices[tr[1]], &C = m.vertices[tr[2]];
        const Vector3 nt = cross(B - A, C - A);
        const double den = dot(nt, cs);
        // Column parameter of the crossing (in-plane triangle: its centroid's projection).
        const double tc = den != 0 ? dot(nt, A - P) / den
                                   : dot((1.0 / 3) * ((A - P) + (B - P) + (C - P)), cs) / dot(cs, cs);
        ts.push_back(tc);
      }
      if (ts.empty()) continue;
      std::sort(ts.begin(), ts.end());
      // Pixel c is inside iff an odd number of crossings lie at t > c.
      std::size_t j = 0;  // crossings at t <= c
      for (int c = 0; c < f.width; ++c) {
        while (j < ts.size() && ts[j] <= c) ++j;
        if ((ts.size() - j) % 2) img.labels[std::size_t(r) * f.width + c] = m.label;
      }
    }
  }
  return img;
}

}  // namespace xsect::ingest
