// Voxel grids, sphere-phantom truth volumes, and the comparison of two label volumes
// (Dice, counts, symmetric surface distances by an exact separable distance transform).
// Plain types only (no CGAL, no ITK).
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>

#include "xsect/common/errors.h"
#include "xsect/eval/evaluate.h"

namespace xsect::eval {

VoxelGrid sphere_truth_grid(const SpherePhantom& ph, double spacing_mm) {
  return box_grid(truth_box(ph), spacing_mm);
}

std::vector<std::int32_t> rasterize_closed_surfaces(const std::vector<meshing::LabelSurface>& surfaces,
                                                    const std::vector<std::string>& names,
                                                    const VoxelGrid& g) {
  XSECT_CHECK(names.size() == surfaces.size(), "one name per surface");
  std::vector<std::int32_t> out(g.voxel_count(), 0);
  for (std::size_t s = 0; s < surfaces.size(); ++s) {
    const meshing::LabelSurface& ls = surfaces[s];
    if (ls.label == 0)
      throw InputError(names[s], std::nullopt, "truth", "a truth surface needs a label other than 0");
    // Alone as an interface mesh: outward normals, so the label is behind every triangle.
    meshing::InterfaceMesh m;
    m.vertices = ls.vertices;
    m.triangles = ls.triangles;
    m.label_front.assign(ls.triangles.size(), 0);
    m.label_back.assign(ls.triangles.size(), ls.label);
    RasterizeStats st;
    const std::vector<std::int32_t> in = rasterize_labels(m, g, &st);
    if (st.bad_winding_voxels)
      throw InputError(names[s], std::nullopt, "truth",
                       "not a closed, consistently oriented surface (" +
                           std::to_string(st.bad_winding_voxels) + " voxel centres with winding other than 0 or 1)");
    for (std::size_t v = 0; v < out.size(); ++v)
      if (in[v]) out[v] = ls.label;
  }
  return out;
}

std::vector<std::int32_t> rasterize_sphere_phantom(const SpherePhantom& ph, const VoxelGrid& g) {
  std::vector<std::int32_t> v(g.voxel_count());
  std::size_t n = 0;
  for (int k = 0; k < g.size[2]; ++k)
    for (int j = 0; j < g.size[1]; ++j)
      for (int i = 0; i < g.size[0]; ++i) v[n++] = label_at(ph, g.centre(i, j, k));
  return v;
}

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

/// 1D squared distance transform (Felzenszwalb & Huttenlocher 2012) of f with sample
/// spacing h: d[i] = min_q f[q] + (h(i - q))². Entries of f may be +inf (no feature).
void edt_1d(const double* f, double* d, int n, double h, std::vector<int>& v,
            std::vector<double>& z) {
  v.resize(std::size_t(n));
  z.resize(std::size_t(n) + 1);
  const double h2 = h * h;
  int m = -1;  // last parabola of the lower envelope
  for (int q = 0; q < n; ++q) {
    if (f[q] == kInf) continue;
    double s = -kInf;
    while (m >= 0) {
      const int p = v[m];
      s = ((f[q] + h2 * q * q) - (f[p] + h2 * double(p) * p)) / (2 * h2 * (q - p));
      if (s <= z[m]) --m;
      else break;
    }
    ++m;
    v[m] = q;
    z[m] = m == 0 ? -kInf : s;
    z[m + 1] = kInf;
  }
  if (m < 0) {
    std::fill(d, d + n, kInf);
    return;
  }
  int r = 0;
  for (int i = 0; i < n; ++i) {
    while (z[r + 1] < i) ++r;
    const double di = h * (i - v[r]);
    d[i] = di * di + f[v[r]];
  }
}

/// Squared distance (mm²) to the nearest feature voxel, on a box of size b (x fastest).
std::vector<double> edt_3d(std::vector<double> f, const std::array<int, 3>& b,
                           const std::array<double, 3>& h) {
  std::vector<int> v;
  std::vector<double> z, line, out;
  const std::size_t sx = 1, sy = std::size_t(b[0]), sz = std::size_t(b[0]) * b[1];
  const std::size_t stride[3] = {sx, sy, sz};
  for (int axis = 0; axis < 3; ++axis) {
    const int n = b[axis];
    line.resize(std::size_t(n));
    out.resize(std::size_t(n));
    const int o1 = (axis + 1) % 3, o2 = (axis + 2) % 3;
    for (int c2 = 0; c2 < b[o2]; ++c2)
      for (int c1 = 0; c1 < b[o1]; ++c1) {
        const std::size_t base = std::size_t(c1) * stride[o1] + std::size_t(c2) * stride[o2];
        for (int t = 0; t < n; ++t) line[t] = f[base + std::size_t(t) * stride[axis]];
        edt_1d(line.data(), out.data(), n, h[axis], v, z);
        for (int t = 0; t < n; ++t) f[base + std::size_t(t) * stride[axis]] = out[t];
      }
  }
  return f;
}

struct Counts {
  std::size_t truth = 0, recon = 0, both = 0;
  std::vector<std::size_t> truth_boundary, recon_boundary;  // voxel indices
};

bool is_boundary(const std::vector<std::int32_t>& v, const VoxelGrid& g, int i, int j, int k,
                 std::size_t idx) {
  const std::int32_t l = v[idx];
  const std::size_t sx = 1, sy = std::size_t(g.size[0]), sz = sy * std::size_t(g.size[1]);
  if (i == 0 || i == g.size[0] - 1 || j == 0 || j == g.size[1] - 1 || k == 0 ||
      k == g.size[2] - 1)
    return true;
  return v[idx - sx] != l || v[idx + sx] != l || v[idx - sy] != l || v[idx + sy] != l ||
         v[idx - sz] != l || v[idx + sz] != l;
}

/// Distances (mm) from every voxel of `from` to the nearest voxel of `to`, on their box.
void surface_distances(const VoxelGrid& g, const std::vector<std::size_t>& from,
                       const std::vector<std::size_t>& to, std::array<int, 3> lo,
                       std::array<int, 3> hi, std::vector<double>& out) {
  const std::array<int, 3> b{hi[0] - lo[0] + 1, hi[1] - lo[1] + 1, hi[2] - lo[2] + 1};
  const std::size_t nx = std::size_t(g.size[0]), nxy = nx * std::size_t(g.size[1]);
  auto local = [&](std::size_t idx) {
    const int i = int(idx % nx), j = int((idx / nx) % std::size_t(g.size[1])), k = int(idx / nxy);
    return std::size_t(i - lo[0]) + std::size_t(b[0]) * (std::size_t(j - lo[1]) + std::size_t(b[1]) * std::size_t(k - lo[2]));
  };
  std::vector<double> f(std::size_t(b[0]) * b[1] * b[2], kInf);
  for (std::size_t idx : to) f[local(idx)] = 0;
  const std::vector<double> d2 = edt_3d(std::move(f), b, g.spacing);
  for (std::size_t idx : from) out.push_back(std::sqrt(d2[local(idx)]));
}

}  // namespace

Evaluation compare_label_volumes(const VoxelGrid& g, const std::vector<std::int32_t>& truth,
                                 const std::vector<std::int32_t>& recon) {
  check_voxel_grid(g, "grid");
  XSECT_CHECK(truth.size() == g.voxel_count() && recon.size() == g.voxel_count(),
              "label volumes do not match the grid");
  Evaluation e;
  e.grid = g;
  std::map<std::int32_t, Counts> per;
  std::size_t idx = 0;
  for (int k = 0; k < g.size[2]; ++k)
    for (int j = 0; j < g.size[1]; ++j)
      for (int i = 0; i < g.size[0]; ++i, ++idx) {
        const std::int32_t t = truth[idx], r = recon[idx];
        if (t != r) ++e.voxels_differing;
        if (t != 0) {
          Counts& c = per[t];
          ++c.truth;
          if (t == r) ++c.both;
          if (is_boundary(truth, g, i, j, k, idx)) c.truth_boundary.push_back(idx);
        }
        if (r != 0) {
          Counts& c = per[r];
          ++c.recon;
          if (is_boundary(recon, g, i, j, k, idx)) c.recon_boundary.push_back(idx);
        }
      }

  const std::size_t nx = std::size_t(g.size[0]), nxy = nx * std::size_t(g.size[1]);
  double dice_sum = 0;
  std::vector<double> dist;
  for (auto& [label, c] : per) {
    LabelScore s;
    s.label = label;
    s.truth_voxels = c.truth;
    s.reconstruction_voxels = c.recon;
    s.intersection_voxels = c.both;
    s.dice = 2.0 * double(c.both) / double(c.truth + c.recon);
    if (c.truth > 0) {
      ++e.truth_labels;
      dice_sum += s.dice;
    }
    if (!c.truth_boundary.empty() && !c.recon_boundary.empty()) {
      std::array<int, 3> lo{g.size[0], g.size[1], g.size[2]}, hi{-1, -1, -1};
      for (const auto* list : {&c.truth_boundary, &c.recon_boundary})
        for (std::size_t v : *list) {
          const int q[3] = {int(v % nx), int((v / nx) % std::size_t(g.size[1])), int(v / nxy)};
          for (int a = 0; a < 3; ++a) {
            lo[a] = std::min(lo[a], q[a]);
            hi[a] = std::max(hi[a], q[a]);
          }
        }
      dist.clear();
      surface_distances(g, c.truth_boundary, c.recon_boundary, lo, hi, dist);
      surface_distances(g, c.recon_boundary, c.truth_boundary, lo, hi, dist);
      double sum = 0;
      for (double d : dist) sum += d;
      std::sort(dist.begin(), dist.end());
      s.mean_surface_distance_mm = sum / double(dist.size());
      const std::size_t rank = std::size_t(std::ceil(0.95 * double(dist.size())));
      s.hd95_mm = dist[std::max<std::size_t>(rank, 1) - 1];
      s.hausdorff_mm = dist.back();
    }
    e.labels.push_back(s);
  }
  e.mean_dice = e.truth_labels ? dice_sum / double(e.truth_labels) : 0.0;
  return e;
}

Evaluation evaluate_reconstruction(const meshing::InterfaceMesh& m, const VoxelGrid& g,
                                   const std::vector<std::int32_t>& truth) {
  RasterizeStats st;
  const std::vector<std::int32_t> recon = rasterize_labels(m, g, &st);
  Evaluation e = compare_label_volumes(g, truth, recon);
  e.raster = st;
  return e;
}

std::string evaluation_to_json(const Evaluation& e) {
  using nlohmann::json;
  auto opt = [](const std::optional<double>& v) { return v ? json(*v) : json(nullptr); };
  json j;
  j["format"] = "xsect-evaluation";
  j["version"] = 1;
  j["truth"] = e.truth_source;
  j["reconstruction"] = e.reconstruction_source;
  const VoxelGrid& g = e.grid;
  j["grid"] = {{"size", {g.size[0], g.size[1], g.size[2]}},
               {"origin", {g.origin.x, g.origin.y, g.origin.z}},
               {"spacing", {g.spacing[0], g.spacing[1], g.spacing[2]}},
               {"direction", g.direction}};
  j["mean_dice"] = e.mean_dice;
  j["truth_labels"] = e.truth_labels;
  j["voxels_differing"] = e.voxels_differing;
  j["rasterize"] = {{"surfaces", e.raster.surfaces},
                    {"crossings", e.raster.crossings},
                    {"overlap_voxels", e.raster.overlap_voxels},
                    {"bad_winding_voxels", e.raster.bad_winding_voxels},
                    {"seconds", e.raster.seconds}};
  json labels = json::array();
  for (const LabelScore& s : e.labels)
    labels.push_back({{"label", s.label},
                      {"dice", s.dice},
                      {"truth_voxels", s.truth_voxels},
                      {"reconstruction_voxels", s.reconstruction_voxels},
                      {"intersection_voxels", s.intersection_voxels},
                      {"mean_surface_distance_mm", opt(s.mean_surface_distance_mm)},
                      {"hd95_mm", opt(s.hd95_mm)},
                      {"hausdorff_mm", opt(s.hausdorff_mm)}});
  j["labels"] = labels;
  return j.dump(2) + "\n";
}

std::string evaluation_table(const Evaluation& e) {
  std::ostringstream o;
  char buf[200];
  std::snprintf(buf, sizeof buf, "%8s %7s %12s %12s %9s %9s %9s\n", "label", "dice", "truth_vox",
                "recon_vox", "mean_mm", "hd95_mm", "max_mm");
  o << buf;
  auto mm = [](const std::optional<double>& v) {
    char b[32];
    if (v) std::snprintf(b, sizeof b, "%9.3f", *v);
    else std::snprintf(b, sizeof b, "%9s", "-");
    return std::string(b);
  };
  for (const LabelScore& s : e.labels) {
    std::snprintf(buf, sizeof buf, "%8d %7.4f %12zu %12zu ", s.label, s.dice, s.truth_voxels,
                  s.reconstruction_voxels);
    o << buf << mm(s.mean_surface_distance_mm) << " " << mm(s.hd95_mm) << " "
      << mm(s.hausdorff_mm) << "\n";
  }
  std::snprintf(buf, sizeof buf, "mean dice %.4f over %zu truth labels (%zu x %d x %d voxels)\n",
                e.mean_dice, e.truth_labels, std::size_t(e.grid.size[0]), e.grid.size[1],
                e.grid.size[2]);
  o << buf;
  if (e.raster.overlap_voxels || e.raster.bad_winding_voxels) {
    std::snprintf(buf, sizeof buf,
                  "warning: reconstruction not a valid partition: %zu voxels in several "
                  "surfaces, %zu with winding other than 0/1\n",
                  e.raster.overlap_voxels, e.raster.bad_winding_voxels);
    o << buf;
  }
  return o.str();
}

}  // namespace xsect::eval
