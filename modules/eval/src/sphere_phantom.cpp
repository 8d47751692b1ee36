// Sphere phantoms: the ground truth, the plane families and the truth JSON.
// The exact overlay is in sphere_phantom_overlay.cpp (CGAL); nothing here includes CGAL.
#include "xsect/eval/sphere_phantom.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>
#include <random>
#include <sstream>

#include "phantom_overlay.h"
#include "xsect/common/errors.h"

namespace xsect::eval {
namespace {

constexpr double kPi = 3.14159265358979323846;

Point3 normalized(const Point3& a) { return (1.0 / norm(a)) * a; }

Point3 centroid(const SpherePhantom& ph) {
  Point3 c;
  for (const auto& s : ph.spheres) c = c + s.center;
  return (1.0 / static_cast<double>(ph.spheres.size())) * c;
}

// Extent radius: every sphere lies in the ball of this radius about the centroid.
double extent_radius(const SpherePhantom& ph, const Point3& c) {
  double r = 0;
  for (const auto& s : ph.spheres) r = std::max(r, norm(s.center - c) + s.radius);
  return r;
}

// Portable uniform doubles in [0, 1) from the standard-defined mt19937_64 sequence
// (std::uniform_real_distribution is implementation-defined, this is not).
struct Rng {
  explicit Rng(std::uint64_t seed) : gen(seed) {}
  double uniform() { return static_cast<double>(gen() >> 11) * 0x1.0p-53; }
  double uniform(double lo, double hi) { return lo + (hi - lo) * uniform(); }
  std::mt19937_64 gen;
};

// A plane with orthonormal in-plane axes and an optional fan known region.
struct Frame {
  Point3 origin, u, v;
  std::optional<Ring2> known;
};

// Right-handed (u, v) for a unit normal n: u from the axis least aligned with n.
void axes_for_normal(const Point3& n, Point3& u, Point3& v) {
  Point3 e{1, 0, 0};
  if (std::abs(n.y) < std::abs(n.x) && std::abs(n.y) <= std::abs(n.z)) e = {0, 1, 0};
  else if (std::abs(n.z) < std::abs(n.x) && std::abs(n.z) < std::abs(n.y)) e = {0, 0, 1};
  u = normalized(cross(e, n));
  v = cross(n, u);
}

// Circles of the phantom in the frame's plane, polygonised with `segments` vertices each.
std::vector<detail::PhantomRing> circle_rings(const SpherePhantom& ph, const Frame& fr,
                                              int segments) {
  std::vector<detail::PhantomRing> rings;
  const Point3 n = cross(fr.u, fr.v);
  for (std::size_t i = 0; i < ph.spheres.size(); ++i) {
    const Sphere& s = ph.spheres[i];
    const Point3 d = s.center - fr.origin;
    const double h = dot(d, n);
    if (std::abs(h) >= s.radius) continue;
    const double rc = std::sqrt((s.radius - h) * (s.radius + h));
    if (rc < 1e-6 * s.radius) continue;  // grazing: taken as missing (header: Limitations)
    const double cx = dot(d, fr.u), cy = dot(d, fr.v);
    detail::PhantomRing r;
    r.bits = 1u << i;
    r.ring.reserve(static_cast<std::size_t>(segments));
    for (int k = 0; k < segments; ++k) {
      const double a = 2 * kPi * k / segments;
      r.ring.push_back({cx + rc * std::cos(a), cy + rc * std::sin(a)});
    }
    rings.push_back(std::move(r));
  }
  return rings;
}

// Fan polygon (annular sector about the apex at the origin, beam along +v), CCW.
Ring2 fan_ring(double opening_deg, double r0, double r1, int segments) {
  const double half = 0.5 * opening_deg * kPi / 180;
  const int n = std::max(2, static_cast<int>(std::ceil(segments * opening_deg / 360.0)));
  Ring2 ring;
  for (int k = 0; k <= n; ++k) {  // outer arc, from +half to -half (CCW seen with v up)
    const double a = half - 2 * half * k / n;
    ring.push_back({r1 * std::sin(a), r1 * std::cos(a)});
  }
  for (int k = 0; k <= n; ++k) {  // inner arc back
    const double a = -half + 2 * half * k / n;
    ring.push_back({r0 * std::sin(a), r0 * std::cos(a)});
  }
  if (signed_area(ring) < 0) std::reverse(ring.begin(), ring.end());
  return ring;
}

void bad_option(const std::string& field, const std::string& problem) {
  throw InputError("phantom options", std::nullopt, field, problem);
}

}  // namespace

SpherePhantom default_sphere_phantom() {
  // Regular tetrahedron of edge a: (±a/2, 0, -a/(2√2)), (0, ±a/2, +a/(2√2)), turned 20°
  // about z, centroid at (10, -20, 40).
  const double a = 30, r = 27, t = 20 * kPi / 180;
  const double h = a / (2 * std::sqrt(2.0));
  const Point3 base[4] = {{a / 2, 0, -h}, {-a / 2, 0, -h}, {0, a / 2, h}, {0, -a / 2, h}};
  const Point3 c{10, -20, 40};
  SpherePhantom ph;
  for (const auto& p : base)
    ph.spheres.push_back(
        {c + Point3{std::cos(t) * p.x - std::sin(t) * p.y, std::sin(t) * p.x + std::cos(t) * p.y,
                    p.z},
         r});
  return ph;
}

sections::Label label_at(const SpherePhantom& ph, const Point3& p) {
  sections::Label l = 0;
  for (std::size_t i = 0; i < ph.spheres.size(); ++i) {
    const Point3 d = p - ph.spheres[i].center;
    if (dot(d, d) < ph.spheres[i].radius * ph.spheres[i].radius) l |= 1 << i;
  }
  return l;
}

Box3 truth_box(const SpherePhantom& ph) {
  XSECT_CHECK(!ph.spheres.empty(), "truth_box of an empty phantom");
  Box3 b{{HUGE_VAL, HUGE_VAL, HUGE_VAL}, {-HUGE_VAL, -HUGE_VAL, -HUGE_VAL}};
  for (const auto& s : ph.spheres) {
    b.min = {std::min(b.min.x, s.center.x - s.radius), std::min(b.min.y, s.center.y - s.radius),
             std::min(b.min.z, s.center.z - s.radius)};
    b.max = {std::max(b.max.x, s.center.x + s.radius), std::max(b.max.y, s.center.y + s.radius),
             std::max(b.max.z, s.center.z + s.radius)};
  }
  const Point3 g = 0.1 * (b.max - b.min);
  return {b.min - g, b.max + g};
}

std::string sphere_label_name(sections::Label id) {
  XSECT_CHECK(id > 0, "sphere label name of label 0");
  std::string s;
  for (int i = 0; i < 26; ++i)
    if (id & (1 << i)) s += static_cast<char>('A' + i);
  return s;
}

std::vector<sections::LabelInfo> sphere_label_table(std::size_t n_spheres) {
  XSECT_CHECK(n_spheres >= 1 && n_spheres <= kMaxPhantomSpheres, "sphere count");
  std::vector<sections::LabelInfo> t;
  const int n = (1 << n_spheres) - 1;
  for (int id = 1; id <= n; ++id) {
    // Hues by the golden ratio (neighbouring ids far apart); darker with more spheres.
    const double hue = std::fmod((id - 1) * 0.6180339887498949, 1.0) * 6;
    int bits = 0;
    for (int b = id; b; b >>= 1) bits += b & 1;
    const double val = 0.95 - 0.12 * (bits - 1), sat = 0.7;
    const int sector = static_cast<int>(hue) % 6;
    const double f = hue - std::floor(hue);
    const double p = val * (1 - sat), q = val * (1 - sat * f), w = val * (1 - sat * (1 - f));
    std::array<double, 3> rgb;
    switch (sector) {
      case 0: rgb = {val, w, p}; break;
      case 1: rgb = {q, val, p}; break;
      case 2: rgb = {p, val, w}; break;
      case 3: rgb = {p, q, val}; break;
      case 4: rgb = {w, p, val}; break;
      default: rgb = {val, p, q}; break;
    }
    t.push_back({id, sphere_label_name(id), rgb});
  }
  return t;
}

void check_sphere_phantom(const SpherePhantom& ph, const std::string& source_name) {
  if (ph.spheres.empty() || ph.spheres.size() > kMaxPhantomSpheres)
    throw InputError(source_name, std::nullopt, "spheres",
                     "needs 1.." + std::to_string(kMaxPhantomSpheres) + " spheres, has " +
                         std::to_string(ph.spheres.size()));
  for (std::size_t i = 0; i < ph.spheres.size(); ++i) {
    const auto& s = ph.spheres[i];
    const std::string f = "spheres[" + std::to_string(i) + "]";
    if (!std::isfinite(s.center.x) || !std::isfinite(s.center.y) || !std::isfinite(s.center.z))
      throw InputError(source_name, std::nullopt, f + ".center", "not finite");
    if (!std::isfinite(s.radius) || !(s.radius > 0))
      throw InputError(source_name, std::nullopt, f + ".radius",
                       "must be finite and > 0, is " + std::to_string(s.radius));
  }
}

std::string to_string(PlaneFamily f) {
  switch (f) {
    case PlaneFamily::parallel: return "parallel";
    case PlaneFamily::orthogonal: return "orthogonal";
    case PlaneFamily::oblique: return "oblique";
    case PlaneFamily::fan: return "fan";
  }
  return "?";
}

std::optional<PlaneFamily> parse_plane_family(std::string_view name) {
  for (auto f : {PlaneFamily::parallel, PlaneFamily::orthogonal, PlaneFamily::oblique,
                 PlaneFamily::fan})
    if (name == to_string(f)) return f;
  return std::nullopt;
}

int default_plane_count(PlaneFamily f) {
  switch (f) {
    case PlaneFamily::parallel: return 15;
    case PlaneFamily::orthogonal: return 3;
    case PlaneFamily::oblique: return 20;
    case PlaneFamily::fan: return 14;
  }
  return 1;
}

int default_segments(PlaneFamily f) {
  switch (f) {
    case PlaneFamily::parallel: return 32;
    case PlaneFamily::orthogonal: return 64;
    case PlaneFamily::oblique: return 12;
    case PlaneFamily::fan: return 12;
  }
  return 64;
}

sections::SectionSet make_sphere_phantom_sections(const SpherePhantom& ph,
                                                  const SpherePhantomOptions& opt,
                                                  SpherePhantomStats* stats) {
  check_sphere_phantom(ph, "phantom");
  const int count = opt.count.value_or(default_plane_count(opt.planes));
  const int segments = opt.segments.value_or(default_segments(opt.planes));
  if (count < 1) bad_option("count", "must be >= 1, is " + std::to_string(count));
  if (segments < 8) bad_option("segments", "must be >= 8, is " + std::to_string(segments));
  if (opt.planes == PlaneFamily::orthogonal && count != 3)
    bad_option("count", "the orthogonal family has exactly 3 planes, asked for " +
                            std::to_string(count));
  if (opt.planes == PlaneFamily::fan) {
    if (!(opt.fan_opening_deg > 0 && opt.fan_opening_deg < 180))
      bad_option("fan_opening_deg", "must be in (0, 180)");
    if (!(opt.fan_min_depth >= 0 && opt.fan_max_depth > opt.fan_min_depth))
      bad_option("fan_max_depth", "needs 0 <= min depth < max depth");
  }

  SpherePhantomStats st;
  st.segments = segments;
  sections::SectionSet out;
  out.labels = sphere_label_table(ph.spheres.size());
  const Point3 c = centroid(ph);
  const double R = extent_radius(ph, c);

  // Overlays one frame; false if rounding broke it (then nothing is added).
  auto add_section = [&](const Frame& fr) -> bool {
    const auto rings = circle_rings(ph, fr, segments);
    if (rings.empty() && !fr.known) return false;
    const detail::PhantomOverlay ov = detail::phantom_overlay(rings, fr.known);
    if (!ov.ok) return false;
    sections::Section s;
    char id[16];
    std::snprintf(id, sizeof id, "s%02zu", out.sections.size());
    s.id = id;
    s.origin = fr.origin;
    s.u = fr.u;
    s.v = fr.v;
    if (ov.known) s.known = std::vector<Polygon2WithHoles>{{*ov.known, {}}};
    s.regions = ov.regions;
    out.sections.push_back(std::move(s));
    return true;
  };
  auto must_add = [&](const Frame& fr, const std::string& what) {
    if (circle_rings(ph, fr, segments).empty() && !fr.known) {
      ++st.skipped_planes;
      return;
    }
    XSECT_CHECK(add_section(fr), "rounded overlay of " + what + " changed combinatorics");
  };

  switch (opt.planes) {
    case PlaneFamily::parallel: {
      double z0 = HUGE_VAL, z1 = -HUGE_VAL;
      for (const auto& s : ph.spheres) {
        z0 = std::min(z0, s.center.z - s.radius);
        z1 = std::max(z1, s.center.z + s.radius);
      }
      for (int k = 0; k < count; ++k) {
        const double z = z0 + (z1 - z0) * (k + 1) / (count + 1);
        must_add({{c.x, c.y, z}, {1, 0, 0}, {0, 1, 0}, std::nullopt},
                 "axial plane z = " + std::to_string(z));
      }
      break;
    }
    case PlaneFamily::orthogonal: {
      must_add({c, {0, 1, 0}, {0, 0, 1}, std::nullopt}, "sagittal plane");
      must_add({c, {0, 0, 1}, {1, 0, 0}, std::nullopt}, "coronal plane");
      must_add({c, {1, 0, 0}, {0, 1, 0}, std::nullopt}, "axial plane");
      break;
    }
    case PlaneFamily::oblique: {
      Rng rng(opt.seed);
      const int max_draws = 1000 * count;
      int draws = 0;
      while (static_cast<int>(out.sections.size()) < count) {
        XSECT_CHECK(++draws <= max_draws, "oblique planes keep missing the phantom");
        const double z = rng.uniform(-1, 1), phi = rng.uniform(0, 2 * kPi);
        const double rho = std::sqrt(std::max(0.0, 1 - z * z));
        const Point3 n = normalized({rho * std::cos(phi), rho * std::sin(phi), z});
        const double offset = rng.uniform(-R, R);
        Frame fr;
        fr.origin = c + offset * n;
        axes_for_normal(n, fr.u, fr.v);
        if (circle_rings(ph, fr, segments).empty()) {
          ++st.redraws;
        } else if (!add_section(fr)) {
          ++st.redraws;
          ++st.rounding_redraws;
        }
      }
      break;
    }
    case PlaneFamily::fan: {
      // Probe sweep: translating along a diagonal above the phantom while tilting about its
      // lateral axis (toward the middle) and turning slightly; seeded hand jitter.
      Rng rng(opt.seed);
      const Ring2 known = fan_ring(opt.fan_opening_deg, opt.fan_min_depth * R,
                                   opt.fan_max_depth * R, segments);
      for (int k = 0; k < count; ++k) {
        const double t = count == 1 ? 0.0 : -1 + 2.0 * k / (count - 1);
        const double beta = (-15 * t + rng.uniform(-2, 2)) * kPi / 180;  // tilt
        const double gamma = (10 * t + rng.uniform(-2, 2)) * kPi / 180;  // turn about z
        const Point3 jitter{rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1)};
        // Rz(gamma) * Rx(beta) applied to lateral (1,0,0) and beam (0,0,-1).
        const Point3 lateral{std::cos(gamma), std::sin(gamma), 0};
        const Point3 beam0{0, std::sin(beta), -std::cos(beta)};
        const Point3 beam{-std::sin(gamma) * beam0.y, std::cos(gamma) * beam0.y, beam0.z};
        Frame fr;
        fr.origin = c + Point3{0.25 * R * t, 0.75 * R * t, 1.15 * R} + jitter;
        fr.u = lateral;
        fr.v = beam;
        fr.known = known;
        must_add(fr, "fan frame " + std::to_string(k));
      }
      break;
    }
  }
  st.count = static_cast<int>(out.sections.size());
  st.vertices = sections::count_vertices(out);
  for (const auto& s : out.sections) st.regions += s.regions.size();
  if (stats) *stats = st;
  return out;
}

std::string truth_to_json(const SpherePhantom& ph) {
  using nlohmann::json;
  json j;
  j["format"] = "xsect-truth";
  j["version"] = 1;
  j["kind"] = "spheres";
  j["spheres"] = json::array();
  for (const auto& s : ph.spheres)
    j["spheres"].push_back(
        {{"center", {s.center.x, s.center.y, s.center.z}}, {"radius", s.radius}});
  j["labels"] = "bitmask";
  const Box3 b = truth_box(ph);
  j["box"] = {{"min", {b.min.x, b.min.y, b.min.z}}, {"max", {b.max.x, b.max.y, b.max.z}}};
  return j.dump(2) + "\n";
}

void write_truth_json(const SpherePhantom& ph, const std::string& path) {
  const std::string text = truth_to_json(ph);
  std::ofstream f(path, std::ios::binary);
  if (!f) throw InputError(path, std::nullopt, "", "cannot open for writing");
  f << text;
  f.close();
  if (!f) throw InputError(path, std::nullopt, "", "write failed");
}

SpherePhantom parse_truth_json(const std::string& text, const std::string& source_name) {
  using nlohmann::json;
  json j;
  try {
    j = json::parse(text);
  } catch (const json::parse_error& e) {
    throw InputError(source_name, std::nullopt, "", std::string("not valid JSON: ") + e.what());
  }
  auto fail = [&](const std::string& field, const std::string& problem) {
    throw InputError(source_name, std::nullopt, field, problem);
  };
  if (!j.is_object()) fail("", "top level must be an object");
  if (!j.contains("format") || j["format"] != "xsect-truth")
    fail("format", "must be \"xsect-truth\"");
  if (!j.contains("version") || !j["version"].is_number_integer() || j["version"] != 1)
    fail("version", "must be 1");
  if (!j.contains("kind") || j["kind"] != "spheres")
    fail("kind", "must be \"spheres\" (the only kind this version knows)");
  if (j.contains("labels") && j["labels"] != "bitmask") fail("labels", "must be \"bitmask\"");
  if (!j.contains("spheres") || !j["spheres"].is_array()) fail("spheres", "must be an array");
  SpherePhantom ph;
  for (std::size_t i = 0; i < j["spheres"].size(); ++i) {
    const json& s = j["spheres"][i];
    const std::string f = "spheres[" + std::to_string(i) + "]";
    if (!s.is_object()) fail(f, "must be an object");
    if (!s.contains("center") || !s["center"].is_array() || s["center"].size() != 3)
      fail(f + ".center", "must be an array of 3 numbers");
    for (const auto& x : s["center"])
      if (!x.is_number()) fail(f + ".center", "must be an array of 3 numbers");
    if (!s.contains("radius") || !s["radius"].is_number()) fail(f + ".radius", "must be a number");
    ph.spheres.push_back({{s["center"][0].get<double>(), s["center"][1].get<double>(),
                           s["center"][2].get<double>()},
                          s["radius"].get<double>()});
  }
  check_sphere_phantom(ph, source_name);
  return ph;
}

SpherePhantom read_truth_json(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  if (!f) throw InputError(path, std::nullopt, "", "cannot open for reading");
  std::stringstream ss;
  ss << f.rdbuf();
  return parse_truth_json(ss.str(), path);
}

}  // namespace xsect::eval
