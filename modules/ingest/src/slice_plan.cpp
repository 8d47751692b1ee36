// xsect slice: frame planning (parallel, orthogonal, oblique, fan, tracked). Plain doubles:
// poses are inputs to the exact pipeline, not decisions of it. No ITK, no CGAL here.
#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <sstream>

#include "xsect/common/errors.h"
#include "xsect/ingest/plus_sequence.h"
#include "xsect/ingest/slice.h"

namespace xsect::ingest {
namespace {

constexpr double kPi = 3.14159265358979323846;

Vector3 unit(const Vector3& a) { return (1.0 / norm(a)) * a; }

Vector3 axis_vector(char a) {
  if (a == 'x') return {1, 0, 0};
  if (a == 'y') return {0, 1, 0};
  return {0, 0, 1};
}

std::string frame_id(const char* prefix, std::size_t k) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%s%03zu", prefix, k);
  return buf;
}

std::array<Point3, 8> corners(const Box3& b) {
  std::array<Point3, 8> c;
  for (int i = 0; i < 8; ++i)
    c[i] = {(i & 1) ? b.max.x : b.min.x, (i & 2) ? b.max.y : b.min.y, (i & 4) ? b.max.z : b.min.z};
  return c;
}

/// Frame on the plane through `p` with orthonormal in-plane axes u, v: covers the box's
/// projection (or opt size centred on the projected box centre).
FramePose frame_on_plane(const std::string& id, const Box3& box, const Point3& p, const Vector3& u,
                         const Vector3& v, double h, const SliceOptions& opt) {
  double u0 = std::numeric_limits<double>::infinity(), u1 = -u0, v0 = u0, v1 = -u0;
  for (const Point3& c : corners(box)) {
    const double a = dot(c - p, u), b = dot(c - p, v);
    u0 = std::min(u0, a), u1 = std::max(u1, a), v0 = std::min(v0, b), v1 = std::max(v1, b);
  }
  FramePose f;
  f.id = id;
  f.col_step = h * u;
  f.row_step = h * v;
  // Pixels are squares of side h; w x h of them cover the projection [u0, u1] x [v0, v1],
  // centred on it (so a volume sliced at its own spacing puts pixel centres on voxel centres).
  f.width = opt.width > 0 ? opt.width : std::max(1, int(std::ceil((u1 - u0) / h)));
  f.height = opt.height > 0 ? opt.height : std::max(1, int(std::ceil((v1 - v0) / h)));
  const double uc = 0.5 * (u0 + u1) - 0.5 * h * (f.width - 1);
  const double vc = 0.5 * (v0 + v1) - 0.5 * h * (f.height - 1);
  f.origin = p + uc * u + vc * v;
  return f;
}

/// u, v completing the unit normal n (u = n x e for the world axis least aligned with n).
void plane_axes(const Vector3& n, Vector3& u, Vector3& v) {
  const double ax = std::abs(n.x), ay = std::abs(n.y), az = std::abs(n.z);
  const Vector3 e = (ax <= ay && ax <= az) ? Vector3{1, 0, 0} : (ay <= az ? Vector3{0, 1, 0} : Vector3{0, 0, 1});
  u = unit(cross(n, e));
  v = cross(n, u);
}

/// In-plane axes of the world plane normal to `axis`: z -> (x, y), x -> (y, z), y -> (x, z)
/// (index order, so a volume with identity direction maps columns to i and rows to j).
void world_plane_axes(char axis, Vector3& u, Vector3& v) {
  u = axis == 'x' ? Vector3{0, 1, 0} : Vector3{1, 0, 0};
  v = axis == 'z' ? Vector3{0, 1, 0} : Vector3{0, 0, 1};
}

/// Uniform double in [0, 1) from the raw 64-bit engine output (std distributions are
/// implementation-defined; this keeps --seed reproducible across standard libraries).
double uniform01(std::mt19937_64& g) { return double(g() >> 11) * (1.0 / 9007199254740992.0); }

}  // namespace

PlaneFamily parse_plane_family(const std::string& s, std::string* tracked_file) {
  if (s == "parallel") return PlaneFamily::parallel;
  if (s == "orthogonal") return PlaneFamily::orthogonal;
  if (s == "oblique") return PlaneFamily::oblique;
  if (s == "fan") return PlaneFamily::fan;
  if (s.rfind("tracked:", 0) == 0 && s.size() > 8) {
    if (tracked_file) *tracked_file = s.substr(8);
    return PlaneFamily::tracked;
  }
  throw InputError("", std::nullopt, "--planes", "unknown plane family '" + s + "'",
                   "use parallel, orthogonal, oblique, fan or tracked:FILE.igs.mha");
}

std::vector<FramePose> plan_frames(const Box3& box, double default_spacing, const SliceOptions& opt,
                                   sections::ReadNotes* notes) {
  const double h = opt.spacing_mm > 0 ? opt.spacing_mm : default_spacing;
  if (!(h > 0) || !std::isfinite(h))
    throw InputError("", std::nullopt, "--spacing", "pixel spacing must be > 0");
  if (opt.count < 1) throw InputError("", std::nullopt, "--count", "must be >= 1, got " + std::to_string(opt.count));
  const Vector3 ext = box.max - box.min;
  if (!(ext.x >= 0 && ext.y >= 0 && ext.z >= 0) || norm(ext) == 0)
    throw InputError("", std::nullopt, "source", "the object's bounding box is empty");
  const Point3 c = box.min + 0.5 * ext;
  const double diag = norm(ext);
  std::vector<FramePose> out;

  switch (opt.family) {
    case PlaneFamily::parallel: {
      const Vector3 n = axis_vector(opt.axis);
      Vector3 u, v;
      world_plane_axes(opt.axis, u, v);
      const double lo = dot(box.min, n), len = dot(ext, n);
      for (int k = 0; k < opt.count; ++k) {
        const Point3 p = c + (lo + (k + 0.5) / opt.count * len - dot(c, n)) * n;
        out.push_back(frame_on_plane(frame_id("p", k), box, p, u, v, h, opt));
      }
      break;
    }
    case PlaneFamily::orthogonal: {
      const char* names[3] = {"x", "y", "z"};
      for (int a = 0; a < 3; ++a) {
        Vector3 u, v;
        world_plane_axes(names[a][0], u, v);
        out.push_back(frame_on_plane(std::string("o") + names[a], box, c, u, v, h, opt));
      }
      break;
    }
    case PlaneFamily::oblique: {
      std::mt19937_64 g(opt.seed);
      for (int k = 0; k < opt.count; ++k) {
        const double z = 2 * uniform01(g) - 1, phi = 2 * kPi * uniform01(g);
        const double r = std::sqrt(std::max(0.0, 1 - z * z));
        const Vector3 n{r * std::cos(phi), r * std::sin(phi), z};
        const double half = 0.5 * (std::abs(n.x) * ext.x + std::abs(n.y) * ext.y + std::abs(n.z) * ext.z);
        const double off = (uniform01(g) - 0.5) * half;  // within 1/4 of the extent along n
        Vector3 u, v;
        plane_axes(n, u, v);
        out.push_back(frame_on_plane(frame_id("q", k), box, c + off * n, u, v, h, opt));
      }
      break;
    }
    case PlaneFamily::fan: {
      const Vector3 down = axis_vector(opt.axis);  // fan direction (into the object)
      const char tilt_axis = opt.axis == 'x' ? 'y' : (opt.axis == 'y' ? 'z' : 'x');
      const Vector3 t = axis_vector(tilt_axis);
      const double margin = 0.05 * diag;
      const Point3 apex = c + (dot(box.min - c, down) - margin) * down;
      double depth = 0;
      for (const Point3& q : corners(box)) depth = std::max(depth, norm(q - apex));
      const double half = opt.fan_half_angle_deg * kPi / 180, sweep = opt.fan_sweep_deg * kPi / 180;
      for (int k = 0; k < opt.count; ++k) {
        const double th = opt.count == 1 ? 0 : -0.5 * sweep + sweep * k / (opt.count - 1);
        // d = down rotated by th about t (t ⟂ down): d = cos·down + sin·(t x down).
        const Vector3 d = std::cos(th) * down + std::sin(th) * cross(t, down);
        // Frame plane spanned by t (columns) and d (rows); apex at the top centre.
        FramePose f;
        f.id = frame_id("fan", k);
        const double w = 2 * depth * std::sin(half);
        f.width = opt.width > 0 ? opt.width : int(std::ceil(w / h)) + 1;
        f.height = opt.height > 0 ? opt.height : int(std::ceil(depth / h)) + 1;
        f.col_step = h * t;
        f.row_step = h * d;
        const double apex_col = 0.5 * (f.width - 1);
        f.origin = apex - apex_col * f.col_step;
        FramePose::Fan fan;
        fan.apex_px = {apex_col, 0};
        fan.dir = {0, 1};
        fan.half_angle_rad = half;
        fan.r_min_px = margin / h;
        fan.r_max_px = depth / h;
        f.fan = fan;
        out.push_back(f);
      }
      break;
    }
    case PlaneFamily::tracked: {
      if (opt.tracked_sequence.empty() || opt.plus_config.empty())
        throw InputError(opt.tracked_sequence, std::nullopt, "--plus-config",
                         "tracked planes need the sequence (tracked:FILE) and --plus-config CFG.json");
      if (opt.spacing_mm > 0)
        throw InputError(opt.plus_config, std::nullopt, "--spacing",
                         "tracked frames take their pixel spacing from the calibration (image_to_probe)",
                         "drop --spacing, or scale image_to_probe's first two columns");
      const PlusConfig cfg = read_plus_config(opt.plus_config);
      const PlusSequencePoses seq = read_plus_sequence_poses(opt.tracked_sequence, cfg, notes);
      const int w = opt.width > 0 ? opt.width : seq.size[0], ht = opt.height > 0 ? opt.height : seq.size[1];
      if (w < 1 || ht < 1)
        throw InputError(opt.tracked_sequence, std::nullopt, "DimSize",
                         "the sequence holds no images, so the frame size is unknown",
                         "give --size WxH (the scan converter's OutputImageSizePixel)");
      // PLUS simulators store 1x1 placeholder images with their poses: frames of one pixel
      // would be sliced and traced to nothing, silently.
      if (opt.width <= 0 && seq.size[0] == 1 && seq.size[1] == 1)
        throw InputError(opt.tracked_sequence, std::nullopt, "DimSize",
                         "the sequence's images are 1x1 placeholders, so the frame size is unknown",
                         "give --size WxH (the scan converter's OutputImageSizePixel)");
      double max_cos = 0;
      for (const PlusFrame& pf : seq.frames) {
        const auto& m = pf.image_to_reference;
        FramePose f;
        f.id = frame_id("frame", std::size_t(pf.index));
        f.width = w, f.height = ht;
        f.origin = {m[0][3], m[1][3], m[2][3]};
        f.col_step = {m[0][0], m[1][0], m[2][0]};
        f.row_step = {m[0][1], m[1][1], m[2][1]};
        // A frame plane needs orthogonal pixel axes: keep the column axis, make the row
        // axis orthogonal (same length). The frame is sampled where this pose says, so
        // the written manifest is self-consistent; the change is noted once.
        const double cu = norm(f.col_step), cv = norm(f.row_step);
        if (!(cu > 0) || !(cv > 0))
          throw InputError(opt.tracked_sequence, f.id, "image_to_reference", "zero pixel axis");
        const double cs = dot(f.col_step, f.row_step) / (cu * cv);
        if (cs != 0) {
          max_cos = std::max(max_cos, std::abs(cs));
          const Vector3 r = f.row_step - (dot(f.row_step, f.col_step) / (cu * cu)) * f.col_step;
          f.row_step = (cv / norm(r)) * r;
        }
        out.push_back(f);
      }
      if (notes && max_cos > 0) {
        std::ostringstream m;
        m << opt.tracked_sequence << ": pixel axes made orthogonal (largest |cos| " << max_cos
          << "; row axis rotated, column axis kept)";
        notes->messages.push_back(m.str());
      }
      break;
    }
  }
  return out;
}

}  // namespace xsect::ingest
