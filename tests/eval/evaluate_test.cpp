// Tests of xsect/eval/evaluate.h and of `xsect evaluate` / `xsect rasterize`.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "common/run_cli.h"
#include "xsect/common/errors.h"
#include "xsect/eval/evaluate.h"
#include "xsect/ingest/label_image_io.h"
#include "xsect/io/mesh_io.h"

using namespace xsect;
using namespace xsect::eval;
namespace fs = std::filesystem;

namespace {

/// Adds the boundary of the box [lo, hi] with `inside` inside and `outside` outside
/// (12 triangles, normals from inside to outside).
void add_box(meshing::InterfaceMesh& m, const Point3& lo, const Point3& hi, int inside,
             int outside) {
  const auto base = std::int32_t(m.vertices.size());
  for (int k = 0; k < 8; ++k)
    m.vertices.push_back({k & 1 ? hi.x : lo.x, k & 2 ? hi.y : lo.y, k & 4 ? hi.z : lo.z});
  // Faces as quads (outward, counter-clockwise seen from outside).
  const int q[6][4] = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4},
                       {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
  for (const auto& f : q)
    for (const auto& t : {std::array<int, 3>{f[0], f[1], f[2]}, std::array<int, 3>{f[0], f[2], f[3]}}) {
      m.triangles.push_back({base + t[0], base + t[1], base + t[2]});
      m.label_back.push_back(inside);
      m.label_front.push_back(outside);
    }
}

VoxelGrid unit_grid(int n) {
  VoxelGrid g;
  g.size = {n, n, n};
  return g;
}

std::size_t count(const std::vector<std::int32_t>& v, std::int32_t l) {
  return std::size_t(std::count(v.begin(), v.end(), l));
}

}  // namespace

TEST(RasterizeLabels, ClosedCubeGivesTheExactVoxelCount) {
  meshing::InterfaceMesh m;
  add_box(m, {2.5, 2.5, 2.5}, {6.5, 7.5, 8.5}, 1, 0);
  RasterizeStats st;
  const auto v = rasterize_labels(m, unit_grid(10), &st);
  EXPECT_EQ(count(v, 1), 4u * 5u * 6u);
  EXPECT_EQ(count(v, 0), 1000u - 120u);
  EXPECT_EQ(v[3 + 10 * (3 + 10 * 3)], 1);
  EXPECT_EQ(v[7 + 10 * (3 + 10 * 3)], 0);
  EXPECT_EQ(st.overlap_voxels, 0u);
  EXPECT_EQ(st.bad_winding_voxels, 0u);
}

TEST(RasterizeLabels, CubeWithFacesThroughVoxelCentresIsHalfOpenByThePerturbation) {
  // Faces at x, y, z = 2 and 6 pass through centres. Perturbation (x - δ, y + ε, z + ε²):
  // x keeps 3..6, y and z keep 2..5, so 4 x 4 x 4 voxels; edges and vertices of the cube
  // lie on rows too, and every row must still cross an even number of times.
  meshing::InterfaceMesh m;
  add_box(m, {2, 2, 2}, {6, 6, 6}, 1, 0);
  RasterizeStats st;
  const auto v = rasterize_labels(m, unit_grid(9), &st);
  EXPECT_EQ(count(v, 1), 64u);
  EXPECT_EQ(v[6 + 9 * (2 + 9 * 2)], 1);
  EXPECT_EQ(v[2 + 9 * (2 + 9 * 2)], 0);
  EXPECT_EQ(v[3 + 9 * (6 + 9 * 3)], 0);
  EXPECT_EQ(st.bad_winding_voxels, 0u);
}

TEST(RasterizeLabels, CubeWithACavityOfAnotherLabelGivesExactCounts) {
  meshing::InterfaceMesh m;
  add_box(m, {0.5, 0.5, 0.5}, {8.5, 8.5, 8.5}, 1, 0);
  add_box(m, {2.5, 2.5, 2.5}, {5.5, 5.5, 5.5}, 2, 1);
  RasterizeStats st;
  const auto v = rasterize_labels(m, unit_grid(10), &st);
  EXPECT_EQ(count(v, 1), 512u - 27u);
  EXPECT_EQ(count(v, 2), 27u);
  EXPECT_EQ(v[4 + 10 * (4 + 10 * 4)], 2);
  EXPECT_EQ(st.surfaces, 2u);
  EXPECT_EQ(st.overlap_voxels, 0u);
  EXPECT_EQ(st.bad_winding_voxels, 0u);
}

TEST(RasterizeLabels, MatchesPointInBoxOnARotatedAnisotropicGrid) {
  VoxelGrid g;
  g.size = {23, 17, 9};
  g.origin = {7.1, -3.2, -1.3};
  g.spacing = {0.5, 0.75, 1.25};
  g.direction = {{{0, -1, 0}, {1, 0, 0}, {0, 0, 1}}};  // columns (0,1,0), (-1,0,0), (0,0,1)
  const Point3 lo{0.3, 0.4, 1.1}, hi{5.3, 7.7, 6.2};
  meshing::InterfaceMesh m;
  add_box(m, lo, hi, 4, 0);
  const auto v = rasterize_labels(m, g);
  std::size_t n = 0, inside = 0;
  for (int k = 0; k < g.size[2]; ++k)
    for (int j = 0; j < g.size[1]; ++j)
      for (int i = 0; i < g.size[0]; ++i, ++n) {
        const Point3 p = g.centre(i, j, k);
        const bool in = p.x > lo.x && p.x < hi.x && p.y > lo.y && p.y < hi.y && p.z > lo.z &&
                        p.z < hi.z;
        inside += in;
        ASSERT_EQ(v[n], in ? 4 : 0) << "voxel " << i << " " << j << " " << k;
      }
  EXPECT_GT(inside, 100u);
}

TEST(RasterizeLabels, RejectsAGridWithZeroSpacingNamingTheField) {
  VoxelGrid g = unit_grid(4);
  g.spacing[1] = 0;
  try {
    rasterize_labels(meshing::InterfaceMesh{}, g);
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_EQ(e.field, "spacing");
  }
  g.spacing[1] = 1;
  g.direction[0][1] = 0.1;  // not orthonormal
  EXPECT_THROW(rasterize_labels(meshing::InterfaceMesh{}, g), InputError);
}

TEST(CompareLabelVolumes, TruthAgainstItselfHasDiceOneAndZeroDistance) {
  meshing::InterfaceMesh m;
  add_box(m, {0.5, 0.5, 0.5}, {8.5, 8.5, 8.5}, 1, 0);
  add_box(m, {2.5, 2.5, 2.5}, {5.5, 5.5, 5.5}, 2, 1);
  const VoxelGrid g = unit_grid(10);
  const auto v = rasterize_labels(m, g);
  const Evaluation e = compare_label_volumes(g, v, v);
  ASSERT_EQ(e.labels.size(), 2u);
  for (const LabelScore& s : e.labels) {
    EXPECT_EQ(s.dice, 1.0);
    ASSERT_TRUE(s.mean_surface_distance_mm && s.hd95_mm && s.hausdorff_mm);
    EXPECT_EQ(*s.mean_surface_distance_mm, 0.0);
    EXPECT_EQ(*s.hausdorff_mm, 0.0);
  }
  EXPECT_EQ(e.mean_dice, 1.0);
  EXPECT_EQ(e.truth_labels, 2u);
  EXPECT_EQ(e.voxels_differing, 0u);
}

TEST(CompareLabelVolumes, OneVoxelShiftOfACubeGivesTheHandComputedScores) {
  // 4x4x4 cube shifted by one voxel along x: |T ∩ R| = 48, Dice = 96/128 = 0.75.
  // Boundary voxels: 56 each; from each side 20 are 1 voxel from the other boundary
  // (16 on the leading face, the 4 inner voxels of the trailing face), 36 are on it.
  VoxelGrid g = unit_grid(10);
  g.spacing = {2.0, 1.0, 1.0};  // distances along x in mm = 2 per voxel
  std::vector<std::int32_t> t(g.voxel_count(), 0), r = t;
  for (int k = 3; k < 7; ++k)
    for (int j = 3; j < 7; ++j)
      for (int i = 2; i < 6; ++i) {
        t[std::size_t(i + 10 * (j + 10 * k))] = 5;
        r[std::size_t(i + 1 + 10 * (j + 10 * k))] = 5;
      }
  const Evaluation e = compare_label_volumes(g, t, r);
  ASSERT_EQ(e.labels.size(), 1u);
  const LabelScore& s = e.labels[0];
  EXPECT_EQ(s.truth_voxels, 64u);
  EXPECT_EQ(s.reconstruction_voxels, 64u);
  EXPECT_EQ(s.intersection_voxels, 48u);
  EXPECT_DOUBLE_EQ(s.dice, 0.75);
  // Leading-face voxels are 2 mm (one x step) away; the 4 inner trailing-face voxels are
  // 1 mm away (a y or z step to the other's side face): (2·16 + 1·4)·2 / 112.
  EXPECT_DOUBLE_EQ(*s.mean_surface_distance_mm, (2.0 * 16 + 1.0 * 4) * 2 / 112);
  EXPECT_DOUBLE_EQ(*s.hd95_mm, 2.0);  // rank ceil(0.95·112) = 107 of 72 zeros, 8 ones, 32 twos
  EXPECT_DOUBLE_EQ(*s.hausdorff_mm, 2.0);
  EXPECT_EQ(e.voxels_differing, 32u);
}

TEST(CompareLabelVolumes, LabelsInOnlyOneVolumeAreListedWithDiceZero) {
  const VoxelGrid g = unit_grid(4);
  std::vector<std::int32_t> t(g.voxel_count(), 0), r = t;
  t[5] = 3;   // only in truth: averaged
  r[10] = 7;  // only in the reconstruction: listed, not averaged
  t[20] = r[20] = 1;
  const Evaluation e = compare_label_volumes(g, t, r);
  ASSERT_EQ(e.labels.size(), 3u);
  EXPECT_EQ(e.labels[0].label, 1);
  EXPECT_EQ(e.labels[0].dice, 1.0);
  EXPECT_EQ(e.labels[1].label, 3);
  EXPECT_EQ(e.labels[1].dice, 0.0);
  EXPECT_FALSE(e.labels[1].mean_surface_distance_mm);
  EXPECT_EQ(e.labels[2].label, 7);
  EXPECT_EQ(e.labels[2].dice, 0.0);
  EXPECT_EQ(e.truth_labels, 2u);
  EXPECT_DOUBLE_EQ(e.mean_dice, 0.5);
  const auto j = nlohmann::json::parse(evaluation_to_json(e));
  EXPECT_TRUE(j["labels"][1]["hd95_mm"].is_null());
  EXPECT_EQ(j["labels"][2]["reconstruction_voxels"], 1);
}

TEST(SphereTruthGrid, CoversTheTruthBoxAtTheSpacingAndLabelsByTheSpheres) {
  SpherePhantom ph;
  ph.spheres = {{{0, 0, 0}, 10}};
  const VoxelGrid g = sphere_truth_grid(ph, 1.0);  // box ±12 -> 24 voxels, centres ±11.5
  EXPECT_EQ(g.size[0], 24);
  EXPECT_DOUBLE_EQ(g.origin.x, -11.5);
  const auto v = rasterize_sphere_phantom(ph, g);
  // Voxel count of the ball ≈ 4/3 π 10³ = 4188.8 (centres on a half-integer lattice).
  EXPECT_NEAR(double(count(v, 1)), 4188.8, 60);
  EXPECT_THROW(sphere_truth_grid(ph, 0.0), InputError);
  EXPECT_THROW(sphere_truth_grid(ph, -1.0), InputError);
}

// --- CLI -------------------------------------------------------------------------------

namespace {

/// OUTDIR with interfaces.vtp of a cube with a cavity, and the exact truth volume as NRRD.
fs::path make_cube_case(const std::string& name, VoxelGrid& g, std::vector<std::int32_t>& truth) {
  const fs::path d = test::fresh_dir(name);
  meshing::InterfaceMesh m;
  add_box(m, {0.7, 0.7, 0.7}, {8.2, 8.2, 8.2}, 1, 0);
  add_box(m, {2.5, 2.5, 2.5}, {5.5, 5.5, 5.5}, 2, 1);
  fs::create_directories(d / "out");
  io::write_interface_vtp(m, (d / "out" / "interfaces.vtp").string());
  g = unit_grid(10);
  g.origin = {0.1, 0.2, 0.3};
  truth = rasterize_labels(m, g);
  ingest::LabelVolume vol;
  vol.size = g.size;
  vol.origin = g.origin;
  vol.spacing = g.spacing;
  vol.values = truth;
  ingest::write_label_volume(vol, (d / "truth.nrrd").string());
  return d;
}

}  // namespace

TEST(EvaluateCli, VolumeTruthOfTheSameMeshGivesDiceOne) {
  VoxelGrid g;
  std::vector<std::int32_t> truth;
  const fs::path d = make_cube_case("eval_cli_volume", g, truth);
  const auto r = test::run_cli("evaluate '" + (d / "out").string() + "' --truth '" +
                               (d / "truth.nrrd").string() + "' --json '" +
                               (d / "e.json").string() + "'");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("mean dice 1.0000 over 2 truth labels"), std::string::npos) << r.out;
  const auto j = nlohmann::json::parse(test::slurp(d / "e.json"));
  EXPECT_EQ(j["format"], "xsect-evaluation");
  EXPECT_EQ(j["mean_dice"], 1.0);
  EXPECT_EQ(j["labels"][1]["label"], 2);
  EXPECT_EQ(j["labels"][1]["truth_voxels"], 27);
  EXPECT_EQ(j["grid"]["origin"][1], 0.2);
  fs::remove_all(d);
}

TEST(RasterizeCli, WritesTheLabelVolumeOnTheReferenceGrid) {
  VoxelGrid g;
  std::vector<std::int32_t> truth;
  const fs::path d = make_cube_case("rasterize_cli", g, truth);
  const auto r = test::run_cli("rasterize '" + (d / "out").string() + "' --reference '" +
                               (d / "truth.nrrd").string() + "' -o '" +
                               (d / "labels.nrrd").string() + "'");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const ingest::LabelVolume v = ingest::read_label_volume((d / "labels.nrrd").string());
  EXPECT_EQ(v.size, g.size);
  EXPECT_EQ(v.origin, g.origin);
  EXPECT_EQ(v.values, truth);
  fs::remove_all(d);
}

TEST(EvaluateCli, ExitCodesZeroOkOneForABadTruthFileNamingItTwoForUsage) {
  VoxelGrid g;
  std::vector<std::int32_t> truth;
  const fs::path d = make_cube_case("eval_cli_codes", g, truth);
  const std::string out = "'" + (d / "out").string() + "'";
  // A truth.json that is not a truth file: exit 1, one line naming it.
  { std::ofstream(d / "bad_truth.json") << "{\"format\": \"xsect-truth\", \"version\": 7}"; }
  auto r = test::run_cli("evaluate " + out + " --truth '" + (d / "bad_truth.json").string() + "'");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("bad_truth.json"), std::string::npos) << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  // A truth volume that does not exist: exit 1 naming it.
  r = test::run_cli("evaluate " + out + " --truth '" + (d / "missing.nrrd").string() + "'");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("missing.nrrd"), std::string::npos) << r.err;
  // Usage: no --truth; --spacing with a volume; OUTDIR missing.
  EXPECT_EQ(test::run_cli("evaluate " + out).exit_code, 2);
  EXPECT_EQ(test::run_cli("evaluate " + out + " --truth '" + (d / "truth.nrrd").string() +
                          "' --spacing 2")
                .exit_code,
            2);
  EXPECT_EQ(test::run_cli("evaluate '" + (d / "nope").string() + "' --truth x.json").exit_code, 2);
  // A folder without interfaces.vtp: exit 1 naming the missing file.
  fs::create_directories(d / "empty");
  { std::ofstream(d / "t.json") << eval::truth_to_json(default_sphere_phantom()); }
  r = test::run_cli("evaluate '" + (d / "empty").string() + "' --truth '" + (d / "t.json").string() + "'");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("interfaces.vtp"), std::string::npos) << r.err;
  fs::remove_all(d);
}

// Measured mean Dice 0.767 at 1 mm (and 0.767 at 0.5 mm; docs/evaluation.md, core of
// commit f7fc053); the floor leaves room for changes of the core, not for a broken one
// (a one-voxel shift of every label already costs ~0.1 on these 1 mm labels).
constexpr double kSpheresOrthogonalDiceFloor = 0.70;

TEST(EvaluateCli, SpherePhantomReconstructionScoresAboveTheMeasuredFloor) {
  // Orthogonal family at 16 segments: the fastest reconstruction of the phantom
  // (measured numbers and commands: docs/evaluation.md "Measured").
  const fs::path d = test::fresh_dir("eval_cli_spheres");
  const std::string D = (d / "ph").string(), R = (d / "rec").string();
  auto r = test::run_cli("phantom spheres --planes orthogonal --segments 16 -o '" + D + "'");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  r = test::run_cli("--quiet reconstruct '" + D + "/sections.json' -o '" + R + "'");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  r = test::run_cli("evaluate '" + R + "' --truth '" + D + "/truth.json' --spacing 1");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(test::slurp(fs::path(R) / "evaluation.json"));
  EXPECT_EQ(j["truth_labels"], 15);
  EXPECT_EQ(j["rasterize"]["overlap_voxels"], 0);
  EXPECT_EQ(j["rasterize"]["bad_winding_voxels"], 0);
  EXPECT_GT(j["mean_dice"].get<double>(), kSpheresOrthogonalDiceFloor) << r.out;
  fs::remove_all(d);
}
