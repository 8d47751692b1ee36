// xsect::fairing on real (small) reconstructions of a one-sphere phantom with known truth.
// Needs xsect::core; compiled only when its header is on the include path.
#include <gtest/gtest.h>

#if __has_include("xsect/core/reconstruct.h")
#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>

#include "common/run_cli.h"

#include "xsect/core/reconstruct.h"
#include "xsect/eval/evaluate.h"
#include "xsect/eval/sphere_phantom.h"
#include "xsect/eval/validate_output.h"
#include "xsect/fairing/fair.h"
#include "xsect/sections/io.h"
#include "xsect/sections/validate.h"

namespace xsect::fairing {
namespace {

// Fairing is for accuracy (issue 5): against a known truth (one sphere, sliced like the
// phantoms), the faired reconstruction must be closer to the truth than the exact
// partition (Dice up, mean surface distance down), stay valid, interpolate every contour
// (fixed vertices bit-identical) and be smoother. This replaces a volume-preservation test:
// the exact partition's volume is not the truth's, so keeping it is the wrong criterion.
/// The opt-in variant of light for sparse data (docs/fairing.md): volume keeping with the
/// toward-interpolant ball. (Closed caps change nothing here: these stacks have no empty
/// section beyond the sphere, every cap is open.)
/// target: light with the target surface (FairOptions::target_sigma 2 mm, docs/fairing.md).
enum class Variant { plain, toward_volume, target };

struct SphereCase {
  eval::PlaneFamily planes;
  int count;
  FairLevel level;
  Variant variant = Variant::plain;
};

std::string to_string(Variant v) {
  return v == Variant::plain ? "" : v == Variant::target ? "_target" : "_toward_volume";
}

class FairSphere : public ::testing::TestWithParam<SphereCase> {};

TEST_P(FairSphere, FairedIsValidInterpolatedSmootherAndCloserToTheTruth) {
  const SphereCase& pc = GetParam();
  eval::SpherePhantom ph;
  ph.spheres = {{{1.5, -2.0, 3.0}, 10.0}};
  eval::SpherePhantomOptions po;
  po.planes = pc.planes;
  po.count = pc.count;
  po.segments = 24;
  const sections::SectionSet s0 = eval::make_sphere_phantom_sections(ph, po);
  const core::Reconstruction rec = core::reconstruct(s0);
  sections::SectionSet s = s0;
  s.box = rec.box.box;  // the sections as used (what `xsect fair` reads)
  const meshing::InterfaceMesh& m = rec.interfaces;
  ASSERT_TRUE(eval::validate_interface_mesh(m, &s).ok());
  const std::vector<VertexConstraint> c = classify_vertices(m, s);
  std::size_t fixed = 0;
  for (const auto& x : c) fixed += x.on_section;
  EXPECT_GE(fixed, static_cast<std::size_t>(pc.count) * 8);

  const eval::VoxelGrid g = eval::sphere_truth_grid(ph, 0.5);
  const std::vector<std::int32_t> truth = eval::rasterize_sphere_phantom(ph, g);
  struct Score { double dice, msd, hd95; };
  auto score = [&](const meshing::InterfaceMesh& mesh) {
    const eval::Evaluation e = eval::evaluate_reconstruction(mesh, g, truth);
    EXPECT_EQ(e.labels.size(), 1u);
    return Score{e.mean_dice, e.labels.at(0).mean_surface_distance_mm.value(), e.labels.at(0).hd95_mm.value()};
  };
  const auto [dice0, msd0, hd0] = score(m);
  {
    const FairLevel lv = pc.level;
    FairOptions o;
    o.level = lv;
    o.keep_volume = o.toward_interpolant = pc.variant == Variant::toward_volume;
    if (pc.variant == Variant::target) {
      o.keep_volume = true;
      o.target_sigma = 2;
    }
    const FairingResult r = fair_interface_mesh(m, s, o);
    const eval::ValidationResult v = eval::validate_interface_mesh(r.mesh, &s);
    for (const auto& i : v.issues) ADD_FAILURE() << to_string(lv) << ": " << i.check << ": " << i.message;
    for (std::size_t i = 0; i < m.vertices.size(); ++i)
      if (c[i].on_section) {
        EXPECT_EQ(r.mesh.vertices[i], m.vertices[i]) << i;
      }
    EXPECT_GT(r.stats.max_move_mm, 0.0);
    // Smoother, except with volume keeping: its least-squares correction follows the exact
    // partition's uneven vertex areas (measured, oblique 5: roughness 0.775 -> 0.864 rad²;
    // docs/fairing.md, Known failures). Printed, not required, for that variant.
    if (pc.variant != Variant::toward_volume) {
      EXPECT_LT(r.stats.roughness_after, r.stats.roughness_before) << to_string(lv) << to_string(pc.variant);
    }
    const auto [dice1, msd1, hd1] = score(r.mesh);
    // Better than the exact partition in Dice and in both surface distances (the 95%
    // distance is resolved at the 0.5 mm voxel: equal is allowed, larger is not).
    EXPECT_GT(dice1, dice0) << to_string(lv) << to_string(pc.variant);
    EXPECT_LT(msd1, msd0) << to_string(lv) << to_string(pc.variant);
    EXPECT_LE(hd1, hd0) << to_string(lv) << to_string(pc.variant);
    if (pc.variant == Variant::toward_volume) {
      EXPECT_LT(r.stats.max_volume_change, 0.01);
    }
    if (pc.variant == Variant::target) {
      EXPECT_GT(r.stats.target_moves, 0u);
    }
    std::printf("[ measured ] %s %d sections, %s%s: Dice %.4f -> %.4f, mean surface distance %.3f -> %.3f mm, "
                "95%% %.3f -> %.3f mm, roughness %.3f -> %.3f rad², volume change max %.4f\n",
                eval::to_string(pc.planes).c_str(), pc.count, to_string(lv).c_str(), to_string(pc.variant).c_str(),
                dice0, dice1, msd0, msd1, hd0, hd1, r.stats.roughness_before, r.stats.roughness_after,
                r.stats.max_volume_change);
  }
}

std::string case_name(const ::testing::TestParamInfo<SphereCase>& info) {
  return eval::to_string(info.param.planes) + "_" + to_string(info.param.level) + to_string(info.param.variant);
}

INSTANTIATE_TEST_SUITE_P(Families, FairSphere,
                         ::testing::Values(SphereCase{eval::PlaneFamily::oblique, 5, FairLevel::light},
                                           SphereCase{eval::PlaneFamily::oblique, 5, FairLevel::full}),
                         case_name);

// The coarse 4-section parallel stack: unbounded Taubin made the mean surface distance worse
// (light 0.486 -> 0.524 mm, full -> 0.505 mm: its few long cap/wall triangles over-smoothed).
// With the displacement bound (FairOptions::max_move_fraction, docs/fairing.md) both improve
// (measured: light and full Dice 0.9219 -> 0.933, 0.486 -> 0.446 mm).
// The opt-in sparse-data variant on the same stacks (docs/fairing.md): it must beat the
// exact partition too (measured: oblique 0.9278 -> 0.9379 Dice, 0.482 -> 0.423 mm, 95%
// 1.732 -> 1.500 mm; parallel 0.9219 -> 0.9284, 0.486 -> 0.464 mm, 1.500 -> 1.500 mm).
INSTANTIATE_TEST_SUITE_P(
    Variants, FairSphere,
    ::testing::Values(SphereCase{eval::PlaneFamily::oblique, 5, FairLevel::light, Variant::toward_volume},
                      SphereCase{eval::PlaneFamily::parallel, 4, FairLevel::light, Variant::toward_volume},
                      SphereCase{eval::PlaneFamily::oblique, 5, FairLevel::light, Variant::target},
                      SphereCase{eval::PlaneFamily::parallel, 4, FairLevel::light, Variant::target}),
    case_name);

INSTANTIATE_TEST_SUITE_P(CoarseParallel, FairSphere,
                         ::testing::Values(SphereCase{eval::PlaneFamily::parallel, 4, FairLevel::light},
                                           SphereCase{eval::PlaneFamily::parallel, 4, FairLevel::full}),
                         case_name);

TEST(ReconstructFairCli, DefaultIsLightNoneIsExactAndTheRecordIsInTheReport) {
  namespace fs = std::filesystem;
  const fs::path d = test::fresh_dir("reconstruct_fair");
  eval::SpherePhantom ph;
  ph.spheres = {{{0, 0, 0}, 8.0}};
  eval::SpherePhantomOptions po;
  po.planes = eval::PlaneFamily::parallel;
  po.count = 3;
  po.segments = 16;
  sections::write_sections_json(eval::make_sphere_phantom_sections(ph, po), (d / "in.json").string());
  auto q = [](const fs::path& p) { return "'" + p.string() + "'"; };
  for (const char* level : {"", "none", "light", "full"}) {
    const fs::path out = d / (std::string("out_") + level);
    const std::string opt = *level ? std::string(" --fair ") + level : std::string();
    const auto r = test::run_cli("-q reconstruct " + q(d / "in.json") + " -o " + q(out) + opt);
    ASSERT_EQ(r.exit_code, 0) << level << r.err;
    const auto rep = nlohmann::json::parse(test::slurp(out / "report.json"));
    const std::string expect = *level ? level : "light";  // the default (docs/fairing.md)
    EXPECT_EQ(rep["options"]["fair"], expect);
    const auto& f = rep.at("fairing");
    EXPECT_EQ(f["options"]["fair"], expect);
    // the displacement bound used is recorded (0 for none: nothing moves)
    EXPECT_EQ(f["options"]["max_move_fraction"].get<double>(), expect == "none" ? 0.0 : 1.0);
    EXPECT_EQ(f["options"]["cap_move_fraction"].get<double>(), 0.0);  // open caps stay
    EXPECT_EQ(f["options"]["keep_volume"].get<bool>(), expect != "none");
    EXPECT_EQ(f["mesh"]["vertices_in"], rep["table1"]["output_vertices"]);
    if (expect == "none") {
      EXPECT_EQ(f["moves"]["max_mm"].get<double>(), 0.0);
    } else {
      EXPECT_GT(f["moves"]["max_mm"].get<double>(), 0.0);
      EXPECT_LT(f["roughness"]["after"].get<double>(), f["roughness"]["before"].get<double>());
    }
    EXPECT_TRUE(f["min_angle"]["after"].contains("median_deg"));
    const auto v = test::run_cli("validate " + q(out) + " --sections " + q(d / "in.json"));
    EXPECT_EQ(v.exit_code, 0) << level << v.out << v.err;
  }
  const auto bad = test::run_cli("reconstruct " + q(d / "in.json") + " -o " + q(d / "x") + " --fair medium");
  EXPECT_EQ(bad.exit_code, 2);
}

}  // namespace
}  // namespace xsect::fairing
#endif
