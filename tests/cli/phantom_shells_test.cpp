// `xsect phantom shells` (docs/phantoms.md): nested ellipsoid shells as a label volume, and the
// issue-5 comparison on it (a 10-slice parallel stack): exact partition vs the default light
// fairing, both validated, scored against the volume (docs/fairing.md).
#include <gtest/gtest.h>

#include <filesystem>
#include <nlohmann/json.hpp>
#include <set>

#include "common/run_cli.h"
#include "xsect/ingest/label_image_io.h"

namespace fs = std::filesystem;
using namespace xsect;

namespace {
std::string q(const fs::path& p) { return "'" + p.string() + "'"; }

double mean_msd(const nlohmann::json& e) {
  double sum = 0;
  for (const auto& l : e.at("labels")) sum += l.at("mean_surface_distance_mm").get<double>();
  return sum / static_cast<double>(e.at("labels").size());
}
}  // namespace

TEST(PhantomShells, NestedLabelsAndFairedTenSliceStackIsValidAndCloserToTheTruth) {
  const fs::path dir = test::fresh_dir("phantom_shells");
  auto r = test::run_cli("phantom shells -o " + q(dir));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const ingest::LabelVolume v = ingest::read_label_volume((dir / "truth.nrrd").string());
  EXPECT_EQ(v.size, (std::array<int, 3>{82, 64, 53}));  // the outer ellipsoid's box + 2 mm at 1 mm
  std::set<std::int32_t> seen(v.values.begin(), v.values.end());
  EXPECT_EQ(seen, (std::set<std::int32_t>{0, 1, 2, 3}));
  EXPECT_EQ(v.at(0, 0, 0), 0);  // a corner is outside
  // The inner ellipsoid's centre (6, -3, 3) mm is the core (label 3); the voxel holding it:
  const int i = static_cast<int>((6 - v.origin.x) / v.spacing[0] + 0.5);
  const int j = static_cast<int>((-3 - v.origin.y) / v.spacing[1] + 0.5);
  const int k = static_cast<int>((3 - v.origin.z) / v.spacing[2] + 0.5);
  EXPECT_EQ(v.at(i, j, k), 3);
  // Nesting: along +x from the core's centre the labels only decrease (3 -> 2 -> 1 -> 0).
  for (int x = i + 1, last = 3; x < v.size[0]; ++x) {
    EXPECT_LE(v.at(x, j, k), last) << x;
    last = v.at(x, j, k);
  }

  r = test::run_cli("-q slice " + q(dir / "truth.nrrd") + " --planes parallel --count 10 -o " + q(dir / "frames"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  r = test::run_cli("-q ingest " + q(dir / "frames" / "frames.frames.json") + " -o " + q(dir / "s.json"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  nlohmann::json e[2];
  const char* level[2] = {"none", "light"};
  for (int n = 0; n < 2; ++n) {
    const fs::path out = dir / level[n];
    r = test::run_cli("-q reconstruct " + q(dir / "s.json") + " -o " + q(out) + " --fair " + level[n]);
    ASSERT_EQ(r.exit_code, 0) << r.err;
    r = test::run_cli("validate " + q(out) + " --sections " + q(dir / "s.json"));
    ASSERT_EQ(r.exit_code, 0) << level[n] << r.out << r.err;
    r = test::run_cli("evaluate " + q(out) + " --truth " + q(dir / "truth.nrrd") + " --json " + q(dir / "e.json"));
    ASSERT_EQ(r.exit_code, 0) << r.err;
    e[n] = nlohmann::json::parse(test::slurp(dir / "e.json"));
    EXPECT_EQ(e[n].at("truth_labels").get<int>(), 3);
  }
  // measured: exact 0.9141 / 0.660 mm, light 0.9238 / 0.611 mm (docs/fairing.md)
  EXPECT_GT(e[1].at("mean_dice").get<double>(), e[0].at("mean_dice").get<double>());
  EXPECT_LT(mean_msd(e[1]), mean_msd(e[0]));
  std::cout << "[ measured ] shells, 10 parallel: mean Dice " << e[0].at("mean_dice").get<double>() << " -> "
            << e[1].at("mean_dice").get<double>() << ", mean surface distance " << mean_msd(e[0]) << " -> "
            << mean_msd(e[1]) << " mm\n";

  r = test::run_cli("phantom shells -o " + q(dir / "truth.nrrd"));  // a file, not a folder
  EXPECT_EQ(r.exit_code, 1) << r.err;
  EXPECT_NE(r.err.find("truth.nrrd"), std::string::npos) << r.err;
  fs::remove_all(dir);
}
