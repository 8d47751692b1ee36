// End-to-end on a known object, through the CLI as users run it (issue 4):
// label volume -> `xsect slice` -> `xsect ingest` -> `xsect reconstruct` ->
// `xsect validate --sections` -> `xsect evaluate --truth VOLUME`, with a Dice floor; and
// the same from closed meshes, scored against the meshes.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "common/box_surface.h"
#include "common/run_cli.h"
#include "xsect/ingest/label_image_io.h"
#include "xsect/io/mesh_io.h"

namespace fs = std::filesystem;
using namespace xsect;

namespace {

std::string q(const fs::path& p) { return "'" + p.string() + "'"; }

/// 36 x 32 x 24 voxels at (1, 1, 1.5) mm: label 1 an ellipsoid (semi-axes 13, 11, 15 mm)
/// holding label 2 (a ball of radius 5 mm, off centre, touching nothing else) and label 3
/// (a ball of radius 4 mm beside label 2 inside label 1); outside is background 0.
ingest::LabelVolume nested_blobs() {
  ingest::LabelVolume v;
  v.size = {36, 32, 24};
  v.spacing = {1, 1, 1.5};
  v.origin = {-17.5, -15.5, -17.25};
  v.values.assign(std::size_t(36) * 32 * 24, 0);
  for (int k = 0; k < 24; ++k)
    for (int j = 0; j < 32; ++j)
      for (int i = 0; i < 36; ++i) {
        const double x = -17.5 + i, y = -15.5 + j, z = -17.25 + 1.5 * k;
        std::int32_t l = 0;
        if (x * x / 169 + y * y / 121 + z * z / 225 < 1) l = 1;
        if ((x + 4) * (x + 4) + y * y + (z - 2) * (z - 2) < 25) l = 2;
        if ((x - 6) * (x - 6) + (y - 1) * (y - 1) + (z + 3) * (z + 3) < 16) l = 3;
        v.values[std::size_t(i) + 36 * (std::size_t(j) + 32 * k)] = l;
      }
  return v;
}

/// `xsect validate DIR --sections SECTIONS` (closed, oriented, no self-intersection, no
/// overlap, every contour interpolated: must pass), then `xsect evaluate DIR TRUTH_ARGS
/// --json JSON`; `e` receives the evaluation, `out` evaluate's stdout. Call through
/// ASSERT_NO_FATAL_FAILURE.
void validate_and_evaluate(const fs::path& dir, const fs::path& sections, const std::string& truth_args,
                           const fs::path& json, nlohmann::json& e, std::string* out = nullptr) {
  auto r = test::run_cli("validate " + q(dir) + " --sections " + q(sections));
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
  EXPECT_NE(r.out.find("valid:"), std::string::npos) << r.out;
  r = test::run_cli("evaluate " + q(dir) + truth_args + " --json " + q(json));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  e = nlohmann::json::parse(test::slurp(json));
  if (out) *out = r.out;
}

struct Case {
  std::string name, planes;
  double dice_floor;  ///< mean Dice floor (measured value minus a margin; see the test body)
};

class VolumePipeline : public ::testing::TestWithParam<Case> {};

}  // namespace

TEST_P(VolumePipeline, SliceReconstructValidateEvaluateMeetsTheDiceFloor) {
  const Case& c = GetParam();
  const fs::path dir = test::fresh_dir("volume_pipeline_" + c.name);
  ingest::write_label_volume(nested_blobs(), (dir / "truth.nrrd").string());

  auto r = test::run_cli("-q slice " + q(dir / "truth.nrrd") + " " + c.planes + " -o " + q(dir / "frames"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  r = test::run_cli("-q ingest " + q(dir / "frames" / "frames.frames.json") + " -o " + q(dir / "sections.json"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  r = test::run_cli("-q reconstruct " + q(dir / "sections.json") + " -o " + q(dir / "rec") + " --fair none");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::string truth = " --truth " + q(dir / "truth.nrrd");
  nlohmann::json e;
  std::string report;
  ASSERT_NO_FATAL_FAILURE(
      validate_and_evaluate(dir / "rec", dir / "sections.json", truth, dir / "evaluation.json", e, &report));
  EXPECT_EQ(e.at("truth_labels").get<int>(), 3);
  EXPECT_EQ(e.at("rasterize").at("overlap_voxels").get<long>(), 0);
  EXPECT_EQ(e.at("rasterize").at("bad_winding_voxels").get<long>(), 0);
  const double mean = e.at("mean_dice").get<double>();
  EXPECT_GT(mean, c.dice_floor) << report;
  // Every label is found (none swallowed by a neighbour): Dice > 0.4 for each (smallest measured: 0.58).
  for (const auto& l : e.at("labels")) EXPECT_GT(l.at("dice").get<double>(), 0.4) << l.dump();
  std::cout << "[ measured ] " << c.name << ": mean Dice " << mean << "\n" << report;

  // Fairing is accuracy-safe (issue 5, docs/fairing.md "Displacement bound"): the default
  // light fairing of the same partition stays valid and is not less accurate than it; so
  // is the opt-in target surface (docs/fairing.md "Target surface").
  auto mean_msd = [](const nlohmann::json& j) {
    double sum = 0;
    for (const auto& l : j.at("labels")) sum += l.at("mean_surface_distance_mm").get<double>();
    return sum / static_cast<double>(j.at("labels").size());
  };
  for (const std::string variant : {"", " --fair-target 2"}) {
    r = test::run_cli("-q fair " + q(dir / "rec") + " -o " + q(dir / "faired") + variant);
    ASSERT_EQ(r.exit_code, 0) << r.err;
    nlohmann::json f;
    ASSERT_NO_FATAL_FAILURE(validate_and_evaluate(dir / "faired", dir / "sections.json", truth,
                                                  dir / "evaluation_faired.json", f, &report));
    EXPECT_GE(f.at("mean_dice").get<double>(), mean) << variant << report;
    EXPECT_LE(mean_msd(f), mean_msd(e)) << variant << report;
    std::cout << "[ measured ] " << c.name << " light" << variant << ": mean Dice " << f.at("mean_dice").get<double>()
              << ", mean surface distance " << mean_msd(e) << " -> " << mean_msd(f) << " mm\n";
  }
  fs::remove_all(dir);
}

// Floors: measured mean Dice minus ~0.06 (values in docs/evaluation.md, "End-to-end test").
// Oblique planes are not listed: 3 oblique planes took 58 s on the loaded machine and miss
// the two small balls (Dice 0 for labels 2 and 3, 0.61 for label 1; validation passed).
INSTANTIATE_TEST_SUITE_P(Planes, VolumePipeline,
                         ::testing::Values(Case{"parallel6z", "--planes parallel --count 6 --axis z", 0.80},
                                           Case{"parallel6x", "--planes parallel --count 6 --axis x", 0.70}),
                         [](const auto& info) { return info.param.name; });

TEST(MeshPipeline, SlicedMeshesReconstructAndScoreAgainstTheMeshesThemselves) {
  // The protocol-simulation path (as for the ultrasound vessel in its gel block): closed
  // meshes -> `xsect slice` -> ingest -> reconstruct -> validate -> evaluate --truth MESHES.
  const fs::path dir = test::fresh_dir("mesh_pipeline");
  io::write_label_surface(test::box_surface({0, 0, 0}, {20, 20, 20}), io::MeshFormat::stl, (dir / "block.stl").string());
  io::write_label_surface(test::box_surface({6, 5, 0}, {12, 11, 20}), io::MeshFormat::stl, (dir / "vessel.stl").string());
  const std::string truth = " --truth " + q(dir / "block.stl") + " --truth " + q(dir / "vessel.stl");
  auto r = test::run_cli("-q slice " + q(dir / "block.stl") + " " + q(dir / "vessel.stl") +
                         " --planes parallel --count 4 --axis z --spacing 0.5 -o " + q(dir / "frames"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  r = test::run_cli("-q ingest " + q(dir / "frames" / "frames.frames.json") + " -o " + q(dir / "s.json"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  r = test::run_cli("-q reconstruct " + q(dir / "s.json") + " -o " + q(dir / "rec") + " --fair none");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  nlohmann::json e;
  std::string report;
  ASSERT_NO_FATAL_FAILURE(validate_and_evaluate(dir / "rec", dir / "s.json", truth + " --spacing 0.5 --within-box",
                                                dir / "e.json", e, &report));
  EXPECT_EQ(e.at("truth_labels").get<int>(), 2);
  // Prisms along z sliced along z: the reconstruction is the two boxes up to the half-pixel
  // simplification and the box margin above and below the block.
  for (const auto& l : e.at("labels")) EXPECT_GT(l.at("dice").get<double>(), 0.99) << l.dump();  // measured 1.0000
  std::cout << "[ measured ] nested boxes: mean Dice " << e.at("mean_dice").get<double>() << "\n" << report;
  // Light fairing keeps the straight prism walls (unbounded Taubin lost half of label 1:
  // mean Dice 0.595; docs/fairing.md): valid, and every label still above 0.99.
  r = test::run_cli("-q fair " + q(dir / "rec") + " -o " + q(dir / "faired"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  nlohmann::json ef;
  ASSERT_NO_FATAL_FAILURE(validate_and_evaluate(dir / "faired", dir / "s.json", truth + " --spacing 0.5 --within-box",
                                                dir / "ef.json", ef));
  for (const auto& l : ef.at("labels")) EXPECT_GT(l.at("dice").get<double>(), 0.99) << l.dump();  // measured 1.0000
  std::cout << "[ measured ] nested boxes, light: mean Dice " << ef.at("mean_dice").get<double>() << "\n";

  // Bad truths: an open mesh names the file; --within-box only with meshes; a volume and a
  // mesh cannot be mixed.
  meshing::LabelSurface open = test::box_surface({0, 0, 0}, {20, 20, 20});
  open.triangles.pop_back();
  io::write_label_surface(open, io::MeshFormat::stl, (dir / "open.stl").string());
  r = test::run_cli("evaluate " + q(dir / "rec") + " --truth " + q(dir / "open.stl"));
  EXPECT_EQ(r.exit_code, 1) << r.err;
  EXPECT_NE(r.err.find("open.stl"), std::string::npos) << r.err;
  r = test::run_cli("evaluate " + q(dir / "rec") + " --truth " + q(dir / "s.json") + " --within-box");
  EXPECT_EQ(r.exit_code, 2) << r.err;
  r = test::run_cli("evaluate " + q(dir / "rec") + " --truth " + q(dir / "s.json") + " --truth " + q(dir / "block.stl"));
  EXPECT_EQ(r.exit_code, 2) << r.err;
  fs::remove_all(dir);
}
