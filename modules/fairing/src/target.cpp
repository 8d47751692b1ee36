// The target surface of the fairing (internal.h, docs/fairing.md "Target surface"): the
// exact partition rasterised on a regular grid (meshing::rasterize_labels, exact), each
// label's indicator smoothed by a Gaussian, sampled trilinearly. Doubles only: the field
// decides where a vertex is pulled, never validity (the exact guard's).
//
// The Gaussian is our own separable filter (three 1D passes over each label's bounding box
// plus 3σ) rather than ITK's itk::DiscreteGaussianImageFilter: fairing does not depend on
// ITK (only xsect::ingest does), and a label's field is kept only on its own box (the
// frog's 19 labels on the whole grid would be 19 full volumes).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <string>

#include "internal.h"
#include "xsect/common/errors.h"

namespace xsect::fairing::detail {

namespace {

/// Normalised Gaussian weights w[-R..R] (stored from index 0), R = ceil(3σ/h).
std::vector<float> gaussian_kernel(double sigma_vox) {
  const int R = std::max(1, static_cast<int>(std::ceil(3 * sigma_vox)));
  std::vector<float> w(2 * R + 1);
  double sum = 0;
  for (int k = -R; k <= R; ++k) sum += std::exp(-0.5 * k * k / (sigma_vox * sigma_vox));
  for (int k = -R; k <= R; ++k) w[k + R] = static_cast<float>(std::exp(-0.5 * k * k / (sigma_vox * sigma_vox)) / sum);
  return w;
}

/// One 1D convolution pass along axis `axis` of the n[0]×n[1]×n[2] block v; samples past the
/// block's ends take the end value (replicate: the box faces, where the partition continues).
void convolve_axis(std::vector<float>& v, const std::array<int, 3>& n, int axis, const std::vector<float>& w) {
  const int R = static_cast<int>(w.size() / 2);
  const std::size_t stride = axis == 0 ? 1 : axis == 1 ? std::size_t(n[0]) : std::size_t(n[0]) * n[1];
  const int len = n[axis];
  const int o1 = axis == 0 ? 1 : 0, o2 = axis == 2 ? 1 : 2;  // the other two axes
  std::vector<float> line(len), out(len);
  for (int b = 0; b < n[o2]; ++b)
    for (int a = 0; a < n[o1]; ++a) {
      std::array<int, 3> idx{0, 0, 0};
      idx[o1] = a;
      idx[o2] = b;
      const std::size_t base = std::size_t(idx[0]) + std::size_t(n[0]) * (std::size_t(idx[1]) + std::size_t(n[1]) * idx[2]);
      bool any = false;
      for (int i = 0; i < len; ++i) any = (line[i] = v[base + i * stride]) != 0 || any;
      if (!any) continue;
      for (int i = 0; i < len; ++i) {
        float s = 0;
        for (int k = -R; k <= R; ++k) s += w[k + R] * line[std::clamp(i + k, 0, len - 1)];
        out[i] = s;
      }
      for (int i = 0; i < len; ++i) v[base + i * stride] = out[i];
    }
}

}  // namespace

SmoothedIndicators::SmoothedIndicators(const meshing::InterfaceMesh& m, const Box3& box, double sigma_mm,
                                       double spacing_mm)
    : sigma_(sigma_mm) {
  XSECT_CHECK(sigma_mm > 0 && spacing_mm > 0, "target surface needs sigma > 0 and spacing > 0");
  // The grid covers the mesh (+ the kernel and a voxel) within the box: beyond the mesh's
  // bounding box everything is one label, the smoothed fields are constant there (the frog's
  // box is 3× its extent per axis: 220 M voxels at 1 mm for the box, 17 M for the mesh).
  Box3 ext = box;
  if (!m.vertices.empty()) {
    ext = {m.vertices[0], m.vertices[0]};
    for (const Point3& p : m.vertices)
      ext = {{std::min(ext.min.x, p.x), std::min(ext.min.y, p.y), std::min(ext.min.z, p.z)},
             {std::max(ext.max.x, p.x), std::max(ext.max.y, p.y), std::max(ext.max.z, p.z)}};
    const double pad = 3 * sigma_mm + spacing_mm;
    ext = {{std::max(box.min.x, ext.min.x - pad), std::max(box.min.y, ext.min.y - pad), std::max(box.min.z, ext.min.z - pad)},
           {std::min(box.max.x, ext.max.x + pad), std::min(box.max.y, ext.max.y + pad), std::min(box.max.z, ext.max.z + pad)}};
  }
  {
    double voxels = 1;
    for (const double e : {ext.max.x - ext.min.x, ext.max.y - ext.min.y, ext.max.z - ext.min.z})
      voxels *= std::max(1.0, std::ceil(e / spacing_mm));
    if (!(voxels <= double(std::numeric_limits<std::int32_t>::max()))) {
      char count[32];
      std::snprintf(count, sizeof count, "%.3g", voxels);
      throw InputError("", std::nullopt, "--fair-target-spacing",
                       std::string("target surface grid too large (") + count + " voxels, limit 2^31 - 1)",
                       "use a larger --fair-target-spacing or --fair-target");
    }
  }
  grid_ = meshing::box_grid(ext, spacing_mm);
  const std::vector<std::int32_t> raster = meshing::rasterize_labels(m, grid_);
  const std::array<int, 3> gn = grid_.size;
  const std::vector<float> w = gaussian_kernel(sigma_mm / spacing_mm);
  const int R = static_cast<int>(w.size() / 2);
  labels_ = meshing::labels_in(m);
  fields_.resize(labels_.size());
  // Bounding box of every label's voxels.
  std::vector<std::array<int, 6>> bb(labels_.size(), {gn[0], gn[1], gn[2], -1, -1, -1});
  std::size_t n = 0;
  for (int k = 0; k < gn[2]; ++k)
    for (int j = 0; j < gn[1]; ++j)
      for (int i = 0; i < gn[0]; ++i, ++n) {
        if (raster[n] == 0) continue;
        const int li = index(raster[n]);
        if (li < 0) continue;
        auto& b = bb[li];
        b = {std::min(b[0], i), std::min(b[1], j), std::min(b[2], k), std::max(b[3], i), std::max(b[4], j),
             std::max(b[5], k)};
      }
  for (std::size_t li = 0; li < labels_.size(); ++li) {
    Field& f = fields_[li];
    if (bb[li][3] < 0) continue;  // no voxel centre inside: the field is 0
    for (int c = 0; c < 3; ++c) {
      f.lo[c] = std::max(0, bb[li][c] - R);
      f.n[c] = std::min(gn[c] - 1, bb[li][c + 3] + R) - f.lo[c] + 1;
    }
    f.v.assign(std::size_t(f.n[0]) * f.n[1] * f.n[2], 0.0f);
    for (int k = 0; k < f.n[2]; ++k)
      for (int j = 0; j < f.n[1]; ++j)
        for (int i = 0; i < f.n[0]; ++i) {
          const std::size_t g = std::size_t(i + f.lo[0]) + std::size_t(gn[0]) * (std::size_t(j + f.lo[1]) + std::size_t(gn[1]) * (k + f.lo[2]));
          if (raster[g] == labels_[li]) f.v[std::size_t(i) + std::size_t(f.n[0]) * (std::size_t(j) + std::size_t(f.n[1]) * k)] = 1.0f;
        }
    for (int axis = 0; axis < 3; ++axis) convolve_axis(f.v, f.n, axis, w);
  }
}

int SmoothedIndicators::index(meshing::Label l) const {
  const auto it = std::lower_bound(labels_.begin(), labels_.end(), l);
  return it != labels_.end() && *it == l ? static_cast<int>(it - labels_.begin()) : -1;
}

double SmoothedIndicators::sample(const Field& f, const Point3& p) const {
  if (f.v.empty()) return 0;
  // Continuous index in the field's block (box_grid: identity direction, isotropic spacing);
  // clamped to the grid (outside the box the partition is taken to continue).
  const double q[3] = {(p.x - grid_.origin.x) / grid_.spacing[0], (p.y - grid_.origin.y) / grid_.spacing[1],
                       (p.z - grid_.origin.z) / grid_.spacing[2]};
  int i0[3];
  double t[3];
  for (int c = 0; c < 3; ++c) {
    const double x = std::clamp(q[c], 0.0, double(grid_.size[c] - 1)) - f.lo[c];
    if (x < 0 || x > f.n[c] - 1) return 0;  // outside the label's box (+3σ): nothing of it
    i0[c] = std::min(static_cast<int>(std::floor(x)), std::max(0, f.n[c] - 2));
    t[c] = x - i0[c];
    if (f.n[c] == 1) i0[c] = 0, t[c] = 0;
  }
  auto at = [&](int di, int dj, int dk) {
    const int i = std::min(i0[0] + di, f.n[0] - 1), j = std::min(i0[1] + dj, f.n[1] - 1),
              k = std::min(i0[2] + dk, f.n[2] - 1);
    return double(f.v[std::size_t(i) + std::size_t(f.n[0]) * (std::size_t(j) + std::size_t(f.n[1]) * k)]);
  };
  double s = 0;
  for (int dk = 0; dk < 2; ++dk)
    for (int dj = 0; dj < 2; ++dj)
      for (int di = 0; di < 2; ++di)
        s += (di ? t[0] : 1 - t[0]) * (dj ? t[1] : 1 - t[1]) * (dk ? t[2] : 1 - t[2]) * at(di, dj, dk);
  return s;
}

void SmoothedIndicators::values(const Point3& p, std::vector<double>& out) const {
  out.assign(labels_.size() + 1, 0.0);
  double others = 0;
  for (std::size_t li = 0; li < labels_.size(); ++li) others += (out[li + 1] = sample(fields_[li], p));
  out[0] = std::max(0.0, 1.0 - others);
}

double SmoothedIndicators::value(meshing::Label l, const Point3& p) const {
  if (l != 0) {
    const int li = index(l);
    return li < 0 ? 0.0 : sample(fields_[li], p);
  }
  std::vector<double> v;
  values(p, v);
  return v[0];
}

std::optional<Point3> SmoothedIndicators::zero_along(const Point3& p, const Point3& n, meshing::Label a,
                                                     meshing::Label b, double reach) const {
  const int ia = a == 0 ? 0 : index(a) + 1, ib = b == 0 ? 0 : index(b) + 1;
  if ((a != 0 && ia == 0) || (b != 0 && ib == 0)) return std::nullopt;
  std::vector<double> v;
  // g(t) = F_a − F_b at p + t n (n unit, from a into b): > 0 on a's side.
  auto g = [&](double t) {
    values(p + t * n, v);
    return v[ia] - v[ib];
  };
  const double g0 = g(0);
  if (g0 == 0) return p;
  const double dir = g0 > 0 ? 1.0 : -1.0;  // a still wins here: the interface lies further into b
  const double dt = 0.25 * grid_.spacing[0];
  double t_prev = 0, g_prev = g0;
  for (double t = dt; t <= reach + 0.5 * dt; t += dt) {
    const double tt = std::min(t, reach);
    const double gt = g(dir * tt);
    if ((gt > 0) != (g0 > 0) || gt == 0) {
      const double s = g_prev / (g_prev - gt);  // linear between the two samples
      const double tz = dir * (t_prev + s * (tt - t_prev));
      // The argmax rule: at the zero, a and b must be the largest smoothed indicators (else
      // the pull would be toward an interface of other labels); thin labels whose smoothed
      // indicator never wins keep their place (no target).
      values(p + tz * n, v);
      const double top = std::max(v[ia], v[ib]);
      for (std::size_t c = 0; c < v.size(); ++c)
        if (static_cast<int>(c) != ia && static_cast<int>(c) != ib && v[c] > top) return std::nullopt;
      return p + tz * n;
    }
    t_prev = tt;
    g_prev = gt;
  }
  return std::nullopt;
}

}  // namespace xsect::fairing::detail
