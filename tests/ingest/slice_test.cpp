// xsect slice: simulated scanning of a known object. Volumes are written by the test
// through ingest::write_label_volume and read back, so the real readers are exercised;
// frames are checked through the written manifest's image_to_world.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include <nlohmann/json.hpp>

#include "common/box_surface.h"
#include "common/run_cli.h"
#include "xsect/common/errors.h"
#include "xsect/ingest/ingest.h"
#include "xsect/ingest/label_image_io.h"
#include "xsect/ingest/slice.h"
#include "xsect/io/mesh_io.h"
#include "xsect/sections/io.h"

using namespace xsect;
using namespace xsect::ingest;
namespace fs = std::filesystem;

namespace {

fs::path fresh(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("xsect_slice_" + std::to_string(::getpid()) + "_" + name);
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

/// 12 x 10 x 8 voxels, spacing (1, 1, 2) (or `sp`), rotated by 30° about z, label a
/// function of the voxel index: 0 in a corner block, else 1 + (i/3 + 2*(j/4) + k) % 5.
LabelVolume synthetic_volume(bool rotate, std::array<double, 3> sp = {1, 1, 2}) {
  LabelVolume v;
  v.size = {12, 10, 8};
  v.spacing = sp;
  v.origin = {5, -3, 2};
  if (rotate) {
    const double c = std::cos(0.5236), s = std::sin(0.5236);
    v.direction = {{{c, -s, 0}, {s, c, 0}, {0, 0, 1}}};
  }
  v.values.resize(12 * 10 * 8);
  for (int k = 0; k < 8; ++k)
    for (int j = 0; j < 10; ++j)
      for (int i = 0; i < 12; ++i)
        v.values[std::size_t(i) + 12 * (std::size_t(j) + 10 * k)] = (i < 3 && j < 3) ? 0 : 1 + (i / 3 + 2 * (j / 4) + k) % 5;
  return v;
}

/// Reads a written volume back (through ITK).
LabelVolume roundtrip(const LabelVolume& v, const fs::path& p) {
  write_label_volume(v, p.string());
  return read_label_volume(p.string());
}

/// Nearest voxel of world point w in `v` (test's own inverse of the header geometry:
/// direction is orthonormal, so its inverse is the transpose); false if outside.
bool voxel_of(const LabelVolume& v, const Point3& w, std::array<int, 3>& idx) {
  const Vector3 d = w - v.origin;
  for (int a = 0; a < 3; ++a) {
    const double x = dot(d, v.direction_column(a)) / v.spacing[a];
    const double r = std::round(x);
    if (std::abs(x - r) > 0.499) return false;  // too close to a voxel boundary to judge
    if (r < 0 || r >= v.size[a]) return false;
    idx[a] = int(r);
  }
  return true;
}

struct Written {
  nlohmann::json doc;
  fs::path dir;
};
Written read_manifest(const fs::path& dir) {
  std::ifstream f(dir / "frames.frames.json");
  return {nlohmann::json::parse(f), dir};
}
Point3 apply(const nlohmann::json& m, double c, double r) {
  return {m[0][0].get<double>() * c + m[0][1].get<double>() * r + m[0][3].get<double>(),
          m[1][0].get<double>() * c + m[1][1].get<double>() * r + m[1][3].get<double>(),
          m[2][0].get<double>() * c + m[2][1].get<double>() * r + m[2][3].get<double>()};
}

LabelledMesh box_mesh(Point3 lo, Point3 hi, std::int32_t label) {
  const meshing::LabelSurface s = test::box_surface(lo, hi, label);
  LabelledMesh m;
  m.label = label;
  m.name = "box" + std::to_string(label);
  m.vertices = s.vertices;
  for (const auto& t : s.triangles) m.triangles.push_back({t[0], t[1], t[2]});
  return m;
}

LabelledMesh octahedron(double r) {
  LabelledMesh m;
  m.name = "octahedron";
  m.vertices = {{r, 0, 0}, {-r, 0, 0}, {0, r, 0}, {0, -r, 0}, {0, 0, r}, {0, 0, -r}};
  const int e[4][2] = {{0, 2}, {2, 1}, {1, 3}, {3, 0}};
  for (const auto& q : e) {
    m.triangles.push_back({q[0], q[1], 4});
    m.triangles.push_back({q[1], q[0], 5});
  }
  return m;
}

template <class F>
void expect_input_error(F f, const std::string& needle) {
  try {
    f();
    ADD_FAILURE() << "no InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
  }
}

}  // namespace

TEST(Slice, ParallelStackReproducesTheVolumeLabelsAtTheFramePixels) {
  const fs::path dir = fresh("parallel");
  const LabelVolume vol = roundtrip(synthetic_volume(false), dir / "vol.nrrd");
  SliceOptions opt;
  opt.family = PlaneFamily::parallel;
  opt.count = 8;
  const auto frames = plan_frames(volume_bounds(vol), volume_min_spacing(vol), opt);
  ASSERT_EQ(frames.size(), 8u);
  for (int k = 0; k < 8; ++k) {
    const auto img = sample_volume(vol, frames[std::size_t(k)], "vol.nrrd");
    ASSERT_EQ(img.width, 12);
    ASSERT_EQ(img.height, 10);
    for (int j = 0; j < 10; ++j)
      for (int i = 0; i < 12; ++i) {
        ASSERT_TRUE(img.is_known(i, j));
        ASSERT_EQ(img.at(i, j), vol.at(i, j, k)) << "frame " << k << " pixel " << i << "," << j;
      }
  }
}

TEST(Slice, ObliqueFramesLandWhereTheirImageToWorldSaysInTheVolume) {
  const fs::path dir = fresh("oblique");
  const LabelVolume vol = roundtrip(synthetic_volume(true, {0.8, 1.1, 1.7}), dir / "vol.nrrd");
  SliceOptions opt;
  opt.family = PlaneFamily::oblique;
  opt.count = 5;
  opt.seed = 3;
  opt.spacing_mm = 0.45;
  const auto frames = plan_frames(volume_bounds(vol), 1.0, opt);
  std::vector<LabelImage2D> imgs;
  for (const auto& f : frames) imgs.push_back(sample_volume(vol, f, "vol.nrrd"));
  write_frames(frames, imgs, {{1, "a", {1, 0, 0}}, {2, "b", {0, 1, 0}}, {3, "c", {0, 0, 1}}, {4, "d", {1, 1, 0}}, {5, "e", {0, 1, 1}}},
               (dir / "out").string());
  const Written w = read_manifest(dir / "out");
  ASSERT_EQ(w.doc["frames"].size(), 5u);
  std::size_t checked_known = 0, checked_unknown = 0;
  for (const auto& fr : w.doc["frames"]) {
    const LabelVolume img = read_label_volume((w.dir / fr["image"].get<std::string>()).string());
    ASSERT_TRUE(fr.contains("mask"));  // oblique planes leave the volume's box somewhere
    const LabelVolume mask = read_label_volume((w.dir / fr["mask"].get<std::string>()).string());
    for (int r = 0; r < img.size[1]; ++r)
      for (int c = 0; c < img.size[0]; ++c) {
        const Point3 p = apply(fr["image_to_world"], c, r);
        std::array<int, 3> idx{};
        const bool inside = voxel_of(vol, p, idx);
        if (mask.at(c, r, 0) != 0) {
          if (!inside) continue;  // within 0.001 voxel of a boundary: not judged
          ASSERT_EQ(img.at(c, r, 0), vol.at(idx[0], idx[1], idx[2])) << fr["id"] << " pixel " << c << "," << r;
          ++checked_known;
        } else {
          // Unknown pixels are outside the volume (allowing the boundary band).
          const Vector3 d = p - vol.origin;
          bool out = false;
          for (int a = 0; a < 3; ++a) {
            const double x = dot(d, vol.direction_column(a)) / vol.spacing[a];
            out = out || x < -0.49 || x > vol.size[a] - 0.51;
          }
          ASSERT_TRUE(out) << fr["id"] << " pixel " << c << "," << r;
          ++checked_unknown;
        }
      }
  }
  EXPECT_GT(checked_known, 1000u);
  EXPECT_GT(checked_unknown, 100u);
}

TEST(Slice, ClosedCubeMeshGivesTheExactPixelCountAndTheInnerMeshWins) {
  // Outer box [0,10]^3 label 1, inner box [2,6]x[3,5]x[0,10] label 2 listed last.
  const std::vector<LabelledMesh> meshes = {box_mesh({0, 0, 0}, {10, 10, 10}, 1), box_mesh({2, 3, 0}, {6, 5, 10}, 2)};
  SliceOptions opt;
  opt.family = PlaneFamily::parallel;
  opt.count = 1;  // z = 5
  opt.spacing_mm = 0.5;
  opt.width = opt.height = 30;  // centres at -2.25 + 0.5 k
  const auto frames = plan_frames(meshes_bounds(meshes), 1.0, opt);
  ASSERT_EQ(frames.size(), 1u);
  const auto img = sample_meshes(meshes, frames[0]);
  std::size_t n1 = 0, n2 = 0, n0 = 0;
  for (auto v : img.labels) (v == 1 ? n1 : v == 2 ? n2 : n0)++;
  // Inside the outer box: 20 x 20 centres; inside the inner one: 8 x 4.
  EXPECT_EQ(n2, 32u);
  EXPECT_EQ(n1, 400u - 32u);
  EXPECT_EQ(n0, 900u - 400u);
}

TEST(Slice, RowsThroughMeshVerticesCountEachSheetOnce) {
  // Octahedron |x|+|y|+|z| <= 5 cut at z = 0 with 1 mm pixels on integer centres: row y = 0
  // runs through two vertices, rows y = ±5 touch one. Strictly inside: |x|+|y| <= 4.
  const std::vector<LabelledMesh> meshes = {octahedron(5)};
  SliceOptions opt;
  opt.family = PlaneFamily::parallel;
  opt.count = 1;
  opt.spacing_mm = 1;
  opt.width = opt.height = 15;  // centres at -7 .. 7
  const auto frames = plan_frames(meshes_bounds(meshes), 1.0, opt);
  const auto img = sample_meshes(meshes, frames[0]);
  for (int r = 0; r < 15; ++r)
    for (int c = 0; c < 15; ++c) {
      const Point3 p = frames[0].pixel_to_world(c, r);
      const double l1 = std::abs(p.x) + std::abs(p.y);
      if (l1 < 4.5) {
        EXPECT_EQ(img.at(c, r), 1) << p.x << "," << p.y;
      }
      if (l1 > 5.5) {
        EXPECT_EQ(img.at(c, r), 0) << p.x << "," << p.y;
      }
    }
}

TEST(Slice, OpenMeshIsRefusedNamingAnOpenEdge) {
  LabelledMesh m = box_mesh({0, 0, 0}, {1, 1, 1}, 1);
  m.triangles.pop_back();
  SliceOptions opt;
  opt.count = 1;
  const auto frames = plan_frames(meshes_bounds({m}), 0.1, opt);
  expect_input_error([&] { sample_meshes({m}, frames[0]); }, "not closed");
}

TEST(Slice, FanFramesAreKnownOnlyInsideTheFanAndNeverMeet) {
  const std::vector<LabelledMesh> meshes = {box_mesh({0, 0, 0}, {10, 10, 10}, 1)};
  SliceOptions opt;
  opt.family = PlaneFamily::fan;
  opt.count = 4;
  const auto frames = plan_frames(meshes_bounds(meshes), 0.1, opt);
  ASSERT_EQ(frames.size(), 4u);
  for (const auto& f : frames) {
    ASSERT_TRUE(f.fan);
    const auto img = sample_meshes(meshes, f);
    std::size_t known = 0, labelled = 0;
    for (int r = 0; r < f.height; ++r)
      for (int c = 0; c < f.width; ++c) {
        const double dx = c - f.fan->apex_px.x, dy = r - f.fan->apex_px.y;
        const bool in_fan = std::hypot(dx, dy) >= f.fan->r_min_px && std::hypot(dx, dy) <= f.fan->r_max_px &&
                            std::atan2(std::abs(dx), dy) <= f.fan->half_angle_rad;
        if (std::abs(std::atan2(std::abs(dx), dy) - f.fan->half_angle_rad) > 1e-9) {
          EXPECT_EQ(img.is_known(c, r), in_fan);
        }
        known += img.is_known(c, r);
        labelled += img.is_known(c, r) && img.at(c, r) == 1;
      }
    EXPECT_GT(known, 0u);
    EXPECT_GT(labelled, known / 10);
    EXPECT_LT(labelled, known);
  }
}

TEST(Slice, PlaneFamilyAndCountAreChecked) {
  std::string file;
  EXPECT_EQ(parse_plane_family("tracked:a.igs.mha", &file), PlaneFamily::tracked);
  EXPECT_EQ(file, "a.igs.mha");
  expect_input_error([] { parse_plane_family("spiral"); }, "unknown plane family 'spiral'");
  SliceOptions opt;
  opt.count = 0;
  expect_input_error([&] { plan_frames({{0, 0, 0}, {1, 1, 1}}, 0.1, opt); }, "--count");
}

TEST(Slice, CliObliqueSlicesOfAVolumeIngestAndValidate) {
  const fs::path dir = fresh("cli");
  write_label_volume(synthetic_volume(true), (dir / "vol.nrrd").string());
  const std::string d = (dir / "D").string(), s = (dir / "S.json").string();
  auto r = test::run_cli("slice '" + (dir / "vol.nrrd").string() + "' --planes oblique --count 6 -o '" + d + "'");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("6 frames"), std::string::npos) << r.out;
  r = test::run_cli("ingest '" + d + "/frames.frames.json' -o '" + s + "'");
  ASSERT_EQ(r.exit_code, 0) << r.err;  // ingest validates the sections before writing
  const auto back = sections::read_sections_json(s);
  EXPECT_EQ(back.sections.size(), 6u);
  EXPECT_EQ(back.labels.size(), 5u);
}

TEST(Slice, CliMeshFanFramesIngestAndValidate) {
  const fs::path dir = fresh("cli_mesh");
  meshing::LabelSurface outer, inner;
  for (auto* p : {&outer, &inner}) {
    const LabelledMesh m = p == &outer ? box_mesh({0, 0, 0}, {20, 20, 20}, 1) : box_mesh({6, 6, 6}, {14, 13, 15}, 2);
    p->vertices = m.vertices;
    for (const auto& t : m.triangles) p->triangles.push_back({t[0], t[1], t[2]});
  }
  io::write_label_surface(outer, io::MeshFormat::stl, (dir / "outer.stl").string());
  io::write_label_surface(inner, io::MeshFormat::ply, (dir / "inner.ply").string());
  const std::string d = (dir / "D").string(), s = (dir / "S.json").string();
  auto r = test::run_cli("slice '" + (dir / "outer.stl").string() + "' '" + (dir / "inner.ply").string() +
                         "' --planes fan --count 5 --spacing 0.25 -o '" + d + "'");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  r = test::run_cli("ingest '" + d + "/frames.frames.json' -o '" + s + "'");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto back = sections::read_sections_json(s);
  EXPECT_EQ(back.sections.size(), 5u);
  ASSERT_EQ(back.labels.size(), 2u);
  EXPECT_EQ(back.labels[0].name, "outer");
  for (const auto& sec : back.sections) EXPECT_TRUE(sec.known.has_value());
}

TEST(Slice, CliBadInputsGiveExitCodesAndClearMessages) {
  const fs::path dir = fresh("cli_bad");
  write_label_volume(synthetic_volume(false), (dir / "vol.nrrd").string());
  const std::string vol = "'" + (dir / "vol.nrrd").string() + "'", out = " -o '" + (dir / "D").string() + "'";
  std::ofstream(dir / "junk.nrrd") << "not an image\n";
  auto r = test::run_cli("slice '" + (dir / "junk.nrrd").string() + "' --planes parallel" + out);
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("junk.nrrd"), std::string::npos) << r.err;
  r = test::run_cli("slice '" + (dir / "missing.nrrd").string() + "' --planes parallel" + out);
  EXPECT_EQ(r.exit_code, 2);
  r = test::run_cli("slice " + vol + " --planes spiral" + out);
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("unknown plane family 'spiral'"), std::string::npos) << r.err;
  r = test::run_cli("slice " + vol + " --planes oblique --count 0" + out);
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("--count"), std::string::npos) << r.err;
  r = test::run_cli("slice " + vol + " --planes parallel --size 12by4" + out);
  EXPECT_EQ(r.exit_code, 2);
}

TEST(Slice, TrackedFramesFollowThePlusPosesAndSeeTheVesselInTheGelBlock) {
  // Real data: 85 tracked poses (no images) + the simulator's ImageToProbe calibration.
  const fs::path us = fs::path(XSECT_SHARED_DATA) / "ultrasound_plus";
  if (!fs::exists(us / "SlidingProbeTrackingData.igs.mha")) GTEST_SKIP() << "no shared data";
  const fs::path dir = fresh("tracked");
  std::ofstream(dir / "cfg.json") << R"({"format": "xsect-plus-config", "version": 1,
    "image_to_probe": [[-0.00228039, 0.0860508, -0.00121134, 52.5973],
                       [-0.0860501, -0.00229763, -0.00122624, 35.9178],
                       [-0.00125802, 0.0011783, 0.0860722, 16.3705], [0, 0, 0, 1]]})";
  SliceOptions opt;
  opt.family = PlaneFamily::tracked;
  opt.tracked_sequence = (us / "SlidingProbeTrackingData.igs.mha").string();
  opt.plus_config = (dir / "cfg.json").string();
  expect_input_error([&] { plan_frames({{0, 0, 0}, {1, 1, 1}}, 1, opt); }, "--size");
  opt.spacing_mm = 0.5;
  expect_input_error([&] { plan_frames({{0, 0, 0}, {1, 1, 1}}, 1, opt); }, "--spacing");
  opt.spacing_mm = 0;
  opt.width = 820, opt.height = 616;  // the scan converter's OutputImageSizePixel
  const auto frames = plan_frames({{0, 0, 0}, {1, 1, 1}}, 1, opt);
  ASSERT_EQ(frames.size(), 85u);
  // Frame 0: ImageToReference = ProbeToTracker · ImageToProbe (ReferenceToTracker = I); origin
  // = ProbeToTracker applied to the calibration's translation.
  const double P[3][4] = {{-0.2124741673469544, -0.9769757390022278, -0.01931597664952278, 91.98129272460938},
                          {0.971855640411377, -0.20921990275383, -0.1082755774259567, -50.49953842163086},
                          {0.1017413288354874, -0.04177810624241829, 0.9939332604408264, -10.98241710662842}};
  const double t[3] = {52.5973, 35.9178, 16.3705};
  for (int r = 0; r < 3; ++r) {
    const double o = P[r][0] * t[0] + P[r][1] * t[1] + P[r][2] * t[2] + P[r][3];
    EXPECT_NEAR((r == 0 ? frames[0].origin.x : r == 1 ? frames[0].origin.y : frames[0].origin.z), o, 1e-9);
  }
  EXPECT_NEAR(norm(frames[0].col_step), 0.0861, 1e-4);
  std::vector<LabelledMesh> meshes;
  int label = 1;
  for (const char* f : {"SimulatedUltrasound_GelBlockModel_Reference.stl", "SimulatedUltrasound_VesselModel_Reference.stl"}) {
    const auto s = io::read_label_surface((us / f).string());
    LabelledMesh m;
    m.label = label++;
    m.name = f;
    m.vertices = s.vertices;
    for (const auto& tr : s.triangles) m.triangles.push_back({tr[0], tr[1], tr[2]});
    meshes.push_back(m);
  }
  const auto img = sample_meshes(meshes, frames[40]);
  std::size_t n[3] = {0, 0, 0};
  for (auto v : img.labels) ++n[v];
  EXPECT_GT(n[1], n[2]);      // gel block around
  EXPECT_GT(n[2], 1000u);     // the vessel cross-section, thousands of 0.086 mm pixels
}
