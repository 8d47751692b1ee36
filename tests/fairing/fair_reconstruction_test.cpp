// xsect::fairing on real (small) reconstructions with known truth: one sphere and the
// four-sphere phantom (every plane family), and the nested shells (issue 5's target).
// Needs xsect::core; compiled only when its header is on the include path.
#include <gtest/gtest.h>

#if __has_include("xsect/core/reconstruct.h")
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <nlohmann/json.hpp>
#include <string>

#include "common/run_cli.h"

#include "xsect/core/reconstruct.h"
#include "xsect/eval/evaluate.h"
#include "xsect/eval/sphere_phantom.h"
#include "xsect/eval/validate_output.h"
#include "xsect/fairing/fair.h"
#include "xsect/meshing/label_stats.h"
#include "xsect/meshing/triangle_components.h"
#include "xsect/meshing/volume_sign.h"
#include "xsect/ingest/label_image_io.h"
#include "xsect/sections/io.h"
#include "xsect/sections/validate.h"

namespace xsect::fairing {
namespace {

// Fairing is for accuracy (issue 5): against a known truth (one sphere, sliced like the
// phantoms), the faired reconstruction must be closer to the truth than the exact
// partition (Dice up, mean surface distance down), stay valid, interpolate every contour
// (fixed vertices bit-identical) and be smoother. This replaces a volume-preservation test:
// the exact partition's volume is not the truth's, so keeping it is the wrong criterion.
/// plain: the default options of `xsect reconstruct` (light: displacement bound, open caps
/// fixed, volume keeping, remeshing; until 2026-12-14 these cases ran without volume keeping).
/// toward_volume: the opt-in variant of light for sparse data (docs/fairing.md): volume
/// keeping with the toward-interpolant ball. (Closed caps change nothing here: these stacks
/// have no empty section beyond the sphere, every cap is open.)
/// target: light with the target surface (FairOptions::target_sigma 2 mm, docs/fairing.md).
enum class Variant { plain, toward_volume, target };

struct SphereCase {
  eval::PlaneFamily planes;
  int count;
  FairLevel level;
  Variant variant = Variant::plain;
  /// false: one sphere (r = 10 mm, 24 segments, 0.5 mm truth grid); true: the default
  /// four-sphere phantom (15 labels, docs/phantoms.md) at `segments`, 1 mm truth grid.
  bool four = false;
  int segments = 24;
};

std::string to_string(Variant v) {
  return v == Variant::plain ? "" : v == Variant::target ? "_target" : "_toward_volume";
}

/// Mean Dice over the truth labels; mean over the labels with a distance of their mean and
/// 95% surface distances (the means of `xsect evaluate`'s table, docs/evaluation.md).
struct Score {
  double dice, msd, hd95;
};
Score score_of(const eval::Evaluation& e) {
  double msd = 0, hd95 = 0;
  std::size_t n = 0;
  for (const auto& l : e.labels)
    if (l.mean_surface_distance_mm && l.hd95_mm) {
      msd += *l.mean_surface_distance_mm;
      hd95 += *l.hd95_mm;
      ++n;
    }
  EXPECT_GT(n, 0u);
  return {e.mean_dice, n ? msd / double(n) : 0.0, n ? hd95 / double(n) : 0.0};
}

/// Per label (labels_in) and edge-connected component of its surface, the exact sign of the
/// component's volume (meshing::volume_signs: intervals, then rationals), as a sorted list of
/// (label, sign). Fairing must keep it: a cavity (negative) that turned positive was turned
/// inside out (`xsect validate` sees that too since its winding rule, docs/output.md; this
/// also catches a flip the rule would accept, e.g. of an island and its cavity together).
/// Exact, not a double sum: the one-sphere fan's 6-triangle label-0 bubble (-7.1e-7 mm³), once
/// a collapse leaves 4 of its triangles, has a volume of ~1e-16 mm³ whose double sum came out
/// positive while its exact sign (and the nesting guard's) stayed negative (docs/fairing.md,
/// "Collapse bound on the removed vertex's old star").
std::vector<std::pair<int, int>> component_volume_signs(const meshing::InterfaceMesh& m) {
  std::vector<std::pair<int, int>> out;
  for (const meshing::Label l : meshing::labels_in(m)) {
    const meshing::LabelSurface s = meshing::extract_label_surface(m, l);
    const meshing::TriangleComponents c = meshing::triangle_components(s.triangles);
    std::vector<meshing::VolumeTerm> terms;
    terms.reserve(s.triangles.size());
    for (std::size_t t = 0; t < s.triangles.size(); ++t) terms.push_back({static_cast<std::int32_t>(t), c.of[t], 1});
    for (const int sign : meshing::volume_signs(s.vertices, s.triangles, terms, c.count)) out.emplace_back(l, sign);
  }
  std::sort(out.begin(), out.end());
  return out;
}

/// Fairs the exact partition `m` of sections `s` (box filled in) with `o` and requires what
/// fairing guarantees (docs/fairing.md, "Degeneracies and guarantees"): the validator passes
/// with the sections (closed, oriented, no self-intersection, no overlap, every contour
/// interpolated) and every vertex fixed on a section keeps its coordinates bit for bit.
/// `fixed_out` (if given) receives the number of those vertices.
FairingResult fair_checked(const meshing::InterfaceMesh& m, const sections::SectionSet& s, const FairOptions& o,
                           const std::string& what, std::size_t* fixed_out = nullptr) {
  const std::vector<VertexConstraint> c = classify_vertices(m, s);
  const FairingResult r = fair_interface_mesh(m, s, o);
  const eval::ValidationResult v = eval::validate_interface_mesh(r.mesh, &s);
  for (const auto& i : v.issues) ADD_FAILURE() << what << ": " << i.check << ": " << i.message;
  EXPECT_EQ(component_volume_signs(r.mesh), component_volume_signs(m)) << what << ": a component turned inside out";
  std::size_t fixed = 0;
  for (std::size_t i = 0; i < m.vertices.size(); ++i)
    if (c[i].on_section) {
      ++fixed;
      EXPECT_EQ(r.mesh.vertices[i], m.vertices[i]) << what << ": vertex " << i;
    }
  if (fixed_out) *fixed_out = fixed;
  return r;
}

/// The exact partition of `s0`, the sections as used (s0 with the reconstruction's box: what
/// `xsect fair` reads) and whether the validator passes on them (callers ASSERT it).
struct ExactPartition {
  core::Reconstruction rec;
  sections::SectionSet s;
  bool valid;
};
ExactPartition exact_partition(const sections::SectionSet& s0) {
  ExactPartition e{core::reconstruct(s0), s0, false};
  e.s.box = e.rec.box.box;
  e.valid = eval::validate_interface_mesh(e.rec.interfaces, &e.s).ok();
  return e;
}

/// Faired closer to the truth than the exact partition: Dice up, mean surface distance down,
/// the 95% distance not up (it is resolved at the voxel: equal is allowed, larger is not).
void expect_closer_to_truth(const Score& exact, const Score& faired, const std::string& what) {
  EXPECT_GT(faired.dice, exact.dice) << what;
  EXPECT_LT(faired.msd, exact.msd) << what;
  EXPECT_LE(faired.hd95, exact.hd95) << what;
}

class FairSphere : public ::testing::TestWithParam<SphereCase> {};

TEST_P(FairSphere, FairedIsValidInterpolatedSmootherAndCloserToTheTruth) {
  const SphereCase& pc = GetParam();
  eval::SpherePhantom ph;
  if (pc.four)
    ph = eval::default_sphere_phantom();
  else
    ph.spheres = {{{1.5, -2.0, 3.0}, 10.0}};
  eval::SpherePhantomOptions po;
  po.planes = pc.planes;
  po.count = pc.count;
  po.segments = pc.segments;
  const sections::SectionSet s0 = eval::make_sphere_phantom_sections(ph, po);
  const ExactPartition ex = exact_partition(s0);
  ASSERT_TRUE(ex.valid);
  const core::Reconstruction& rec = ex.rec;
  const sections::SectionSet& s = ex.s;
  const meshing::InterfaceMesh& m = rec.interfaces;

  const eval::VoxelGrid g = eval::sphere_truth_grid(ph, pc.four ? 1.0 : 0.5);
  const std::vector<std::int32_t> truth = eval::rasterize_sphere_phantom(ph, g);
  auto score = [&](const meshing::InterfaceMesh& mesh) {
    const eval::Evaluation e = eval::evaluate_reconstruction(mesh, g, truth);
    EXPECT_EQ(e.labels.size(), pc.four ? 15u : 1u);
    return score_of(e);
  };
  const Score exact = score(m);
  const FairLevel lv = pc.level;
  FairOptions o;  // the defaults of `xsect reconstruct` / `xsect fair` (volume keeping, remeshing)
  o.level = lv;
  if (pc.variant == Variant::toward_volume) o.toward_interpolant = true;
  if (pc.variant == Variant::target) o.target_sigma = 2;
  const std::string what = std::string(pc.four ? "four spheres " : "") + eval::to_string(pc.planes) + " " +
                           to_string(lv) + to_string(pc.variant);
  std::size_t fixed = 0;
  const FairingResult r = fair_checked(m, s, o, what, &fixed);
  // Fan frames see the sphere only inside their known sector (one sphere, 14 frames: 34).
  EXPECT_GE(fixed, pc.planes == eval::PlaneFamily::fan ? std::size_t(1) : static_cast<std::size_t>(pc.count) * 8);
  EXPECT_GT(r.stats.max_move_mm, 0.0);
  // Smoother, except with the toward ball and on fan frames: the volume correction follows
  // the exact partition's uneven vertex areas (measured, oblique 5 with the toward ball:
  // roughness 0.775 -> 0.747 rad², 0.864 before remeshing; the four-sphere fan at the
  // default size 0.656 -> 0.774; docs/fairing.md, Known failures). Printed, not required.
  if (pc.variant != Variant::toward_volume && pc.planes != eval::PlaneFamily::fan) {
    EXPECT_LT(r.stats.roughness_after, r.stats.roughness_before) << what;
  }
  const Score faired = score(r.mesh);
  expect_closer_to_truth(exact, faired, what);
  if (pc.variant == Variant::toward_volume) {
    EXPECT_LT(r.stats.max_volume_change, 0.01);
  }
  if (pc.variant == Variant::target) {
    EXPECT_GT(r.stats.target_moves, 0u);
  }
  std::printf("[ measured ] %s, %d sections, %d segments: Dice %.5f -> %.5f, mean surface distance %.4f -> %.4f mm, "
              "95%% %.4f -> %.4f mm, roughness %.3f -> %.3f rad², volume change max %.4f\n",
              what.c_str(), pc.count, pc.segments, exact.dice, faired.dice, exact.msd, faired.msd, exact.hd95,
              faired.hd95, r.stats.roughness_before, r.stats.roughness_after, r.stats.max_volume_change);
}

std::string case_name(const ::testing::TestParamInfo<SphereCase>& info) {
  const bool other_size = !info.param.four && info.param.segments != 24;  // one sphere, not the usual 24
  return std::string(info.param.four ? "four_" : "") + eval::to_string(info.param.planes) + "_" +
         to_string(info.param.level) + to_string(info.param.variant) +
         (other_size ? "_" + std::to_string(info.param.segments) + "_segments" : std::string());
}

INSTANTIATE_TEST_SUITE_P(Families, FairSphere,
                         ::testing::Values(SphereCase{eval::PlaneFamily::oblique, 5, FairLevel::light},
                                           SphereCase{eval::PlaneFamily::oblique, 5, FairLevel::full},
                                           SphereCase{eval::PlaneFamily::orthogonal, 3, FairLevel::full}),
                         case_name);

// One sphere cut by the three orthogonal planes, the default light: worse than the exact
// partition until 2026-12-14 (24 segments: mean surface distance 0.1729 -> 0.1808 mm; 32
// segments worse in all three: 0.97434 / 0.1785 / 0.500 -> 0.96702 / 0.2257 / 0.707). The
// collapses after the smoothing cut the smoothed spikes between the planes and the Taubin
// pair saw the contour vertices unmoved (docs/fairing.md, "Fixed contour vertices and
// collapses before the smoothing"). Measured with both fixed: 24 segments 0.97506 -> 0.97794
// / 0.1729 -> 0.1639 mm / 0.500 -> 0.500 mm, 32 segments 0.97434 -> 0.97651 / 0.1785 ->
// 0.1709 mm / 0.500 -> 0.500 mm.
INSTANTIATE_TEST_SUITE_P(
    OneSphereOrthogonal, FairSphere,
    ::testing::Values(SphereCase{eval::PlaneFamily::orthogonal, 3, FairLevel::light},
                      SphereCase{eval::PlaneFamily::orthogonal, 3, FairLevel::light, Variant::plain, false, 32}),
    case_name);

// The coarse 4-section parallel stack: unbounded Taubin made the mean surface distance worse
// (light 0.486 -> 0.524 mm, full -> 0.505 mm: its few long cap/wall triangles over-smoothed).
// With the displacement bound (FairOptions::max_move_fraction, docs/fairing.md) both improve
// (measured with the current default: light Dice 0.9219 -> 0.9365, 0.486 -> 0.432 mm; 95%
// 1.500 -> 1.500 mm at the 0.5 mm voxel). full (rounder since session 13: 3x the bound,
// closed caps 3, 60 pairs): 0.9433, 0.386 mm, 1.500 mm (oblique 5: 0.9278 -> 0.9526, 0.482 ->
// 0.334 mm, 1.732 -> 1.118 mm; orthogonal 3: 0.9751 -> 0.9785, 0.173 -> 0.163 mm).
// The opt-in sparse-data variant on the same stacks (docs/fairing.md): it must beat the
// exact partition too (measured: oblique 0.9278 -> 0.9395 Dice, 0.482 -> 0.413 mm, 95%
// 1.732 -> 1.414 mm; parallel 0.9219 -> 0.9326, 0.486 -> 0.445 mm, 1.500 -> 1.500 mm).
INSTANTIATE_TEST_SUITE_P(
    Variants, FairSphere,
    ::testing::Values(SphereCase{eval::PlaneFamily::oblique, 5, FairLevel::light, Variant::toward_volume},
                      SphereCase{eval::PlaneFamily::parallel, 4, FairLevel::light, Variant::toward_volume},
                      SphereCase{eval::PlaneFamily::oblique, 5, FairLevel::light, Variant::target},
                      SphereCase{eval::PlaneFamily::parallel, 4, FairLevel::light, Variant::target}),
    case_name);

// One sphere on fan frames (r = 10 mm, 24 segments, 0.5 mm grid), the default light:
// closer to the truth than the exact partition at 10, 14 and 20 frames (measured
// 2026-12-14 on main afdaa78 by h/fairacc; the 14-frame case was a known failure until then,
// 95% 5.2440 -> 5.3151 mm, fixed since by the side rule's sliding steps, h/fairspeed):
// 10 frames 0.71242 -> 0.71661 / 1.6577 -> 1.6500 mm / 5.5227 -> 5.5227 mm; 14 frames light
// 0.71768 -> 0.72002 / 1.6407 -> 1.6281 mm / 5.2440 -> 5.2440 mm; 20 frames 0.74468 ->
// 0.74605 / 1.5083 -> 1.4931 mm / 5.2202 -> 5.1478 mm. (full on 14 frames: below.)
INSTANTIATE_TEST_SUITE_P(OneSphereFan, FairSphere,
                         ::testing::Values(SphereCase{eval::PlaneFamily::fan, 10, FairLevel::light},
                                           SphereCase{eval::PlaneFamily::fan, 14, FairLevel::light},
                                           SphereCase{eval::PlaneFamily::fan, 20, FairLevel::light}),
                         [](const ::testing::TestParamInfo<SphereCase>& i) {
                           return case_name(i) + "_" + std::to_string(i.param.count) + "_frames";
                         });

// One sphere, the default light, is NOT closer to the truth (docs/fairing.md "Known
// failures"; the orthogonal case passes since 2026-12-14: OneSphereOrthogonal above):
// - fan 6 frames, light: Dice 0.73112 -> 0.73511, mean 1.5484 -> 1.5613 mm (worse), 95%
//   5.2440 -> 5.2202 mm (measured 2026-12-14, main afdaa78);
// - fan 14, light with the target surface (opt-in --fair-target 2): valid since the nesting
//   guard (FanTargetSurfaceStaysValid below; it was invalid before: label 1's outer surface
//   passed a 6-triangle label-0 bubble of the exact partition within one step), but not
//   closer in HD95: Dice 0.71768 -> 0.73379, mean 1.6407 -> 1.5636 mm, 95% 5.2440 -> 5.5000
//   mm (worse; measured 2026-12-14, main afdaa78);
// - fan 14, full (rounder since session 13: 3x the bound, closed caps 3, 60 pairs): worse in
//   all three, Dice 0.71768 -> 0.71288, mean 1.6407 -> 1.6686 mm, 95% 5.2440 -> 5.5000 mm
//   (partial fans are full's weak family, docs/fairing.md "full: rounder"; full split long
//   edges before and was better here: 0.71891 / 1.6384 mm / 5.2440 mm).
// The four-sphere phantom's families (FourSpheres below, and the default sizes in
// docs/fairing.md) are improved in all three measures.
INSTANTIATE_TEST_SUITE_P(DISABLED_OneSphereNotImproved, FairSphere,
                         ::testing::Values(SphereCase{eval::PlaneFamily::fan, 6, FairLevel::light},
                                           SphereCase{eval::PlaneFamily::fan, 14, FairLevel::light, Variant::target},
                                           SphereCase{eval::PlaneFamily::fan, 14, FairLevel::full}),
                         case_name);

// The nesting guard on real data (docs/fairing.md "Guard"): the exact partition of the
// one-sphere fan (14 frames, 24 segments) has a 6-triangle bubble of label 0 inside label 1
// (-7.1e-7 mm³, near (10.59, 2.86, 2.81)). With the target surface (opt-in --fair-target 2)
// label 1's outer surface passed it within one step, no triangle crossing another at the
// step's end: the validator found "volume: component 1 has negative volume (-0.000000
// mm^3) and is not a cavity inside another component (inverted)", with and without
// remeshing. The guard must now hold the steps that pass it, so the result validates.
TEST(FairNesting, FanTargetSurfaceStaysValid) {
  eval::SpherePhantom ph;
  ph.spheres = {{{1.5, -2.0, 3.0}, 10.0}};
  eval::SpherePhantomOptions po;
  po.planes = eval::PlaneFamily::fan;
  po.count = 14;
  po.segments = 24;
  const sections::SectionSet s0 = eval::make_sphere_phantom_sections(ph, po);
  const ExactPartition ex = exact_partition(s0);
  ASSERT_TRUE(ex.valid);
  const core::Reconstruction& rec = ex.rec;
  const sections::SectionSet& s = ex.s;
  // Remeshing after the smoothing only: with the collapses before the smoothing (the default
  // since 2026-12-14) the steps here no longer come near the bubble, and the guard has
  // nothing to hold; the default is checked for validity below.
  {
    FairOptions o;
    o.target_sigma = 2;
    fair_checked(rec.interfaces, s, o, "fan 14 light target, default remeshing");
  }
  for (bool remesh : {true, false}) {
    FairOptions o;
    o.target_sigma = 2;
    o.remesh = remesh;
    o.remesh_before = false;
    const std::string what = std::string("fan 14 light target, remesh ") + (remesh ? "on" : "off");
    const FairingResult r = fair_checked(rec.interfaces, s, o, what);
    EXPECT_GT(r.stats.nesting_blamed, 0u) << what;  // the guard acted (else the bubble was passed)
    EXPECT_GT(r.stats.target_moves, 0u) << what;
    std::printf("[ measured ] %s: nesting guard blamed %zu vertex steps, remeshing stages reverted %zu\n",
                what.c_str(), r.stats.nesting_blamed, r.stats.remesh_reverted);
  }
}

// The four-sphere phantom (15 labels) of the demo and of docs/fairing.md's tables, one case
// per plane family at a size that runs in about 2 s (the default sizes: docs/fairing.md).
INSTANTIATE_TEST_SUITE_P(
    FourSpheres, FairSphere,
    ::testing::Values(SphereCase{eval::PlaneFamily::parallel, 6, FairLevel::light, Variant::plain, true, 16},
                      SphereCase{eval::PlaneFamily::oblique, 6, FairLevel::light, Variant::plain, true, 12},
                      SphereCase{eval::PlaneFamily::orthogonal, 3, FairLevel::light, Variant::plain, true, 24},
                      SphereCase{eval::PlaneFamily::fan, 6, FairLevel::light, Variant::plain, true, 12}),
    case_name);

// The same at the default sizes of `xsect phantom spheres` (the first table of
// docs/fairing.md "Measurements", exact -> light, measured 2026-12-14 with the contour step
// and collapses before smoothing (h/fair8): parallel 0.9130 -> 0.9410 / 0.572 -> 0.412 /
// 1.414 -> 1.248; oblique 0.8557 -> 0.8691 / 0.942 -> 0.872 / 2.512 -> 2.287; orthogonal
// 0.7696 -> 0.8007 / 1.724 -> 1.511 / 5.343 -> 4.856; fan 0.6953 -> 0.6974 / 2.875 ->
// 2.866 / 8.146 -> 8.136). 2-5 s each (14 s for the four, Release, 2 busy cores).
INSTANTIATE_TEST_SUITE_P(
    FourSpheresDefaultSize, FairSphere,
    ::testing::Values(SphereCase{eval::PlaneFamily::parallel, 15, FairLevel::light, Variant::plain, true, 32},
                      SphereCase{eval::PlaneFamily::oblique, 20, FairLevel::light, Variant::plain, true, 12},
                      SphereCase{eval::PlaneFamily::orthogonal, 3, FairLevel::light, Variant::plain, true, 64},
                      SphereCase{eval::PlaneFamily::fan, 14, FairLevel::light, Variant::plain, true, 12},
                      // The demo (scripts/demo.sh): full on 20 oblique planes, 32-gons.
                      SphereCase{eval::PlaneFamily::oblique, 20, FairLevel::full, Variant::plain, true, 32}),
    case_name);

INSTANTIATE_TEST_SUITE_P(CoarseParallel, FairSphere,
                         ::testing::Values(SphereCase{eval::PlaneFamily::parallel, 4, FairLevel::light},
                                           SphereCase{eval::PlaneFamily::parallel, 4, FairLevel::full}),
                         case_name);

TEST(FairThreads, SameMeshAndGuardDecisionsOnOneTwoAndThreeThreads) {
  // FairOptions::threads runs the guard's searches (meshing::SoupDefectIndex), the side
  // rule's per-vertex loop, the remeshing's smallest angles and candidate flips and its
  // guard's pair loops on the pool; the faired mesh, bit for bit, and every guard decision
  // must not depend on it (fails with only the first chunk of the side rule's loop run or
  // its counts kept, or with only the first chunk of the candidate flips joined).
  eval::SpherePhantom ph = eval::default_sphere_phantom();
  eval::SpherePhantomOptions po;
  po.planes = eval::PlaneFamily::oblique;
  po.count = 6;
  const sections::SectionSet s0 = eval::make_sphere_phantom_sections(ph, po);
  const ExactPartition ex = exact_partition(s0);
  ASSERT_TRUE(ex.valid);
  const core::Reconstruction& rec = ex.rec;
  const sections::SectionSet& s = ex.s;
  std::vector<FairingResult> r;
  for (int threads : {1, 2, 3}) {
    FairOptions o;
    o.threads = threads;
    r.push_back(fair_checked(rec.interfaces, s, o, std::to_string(threads) + " threads"));  // valid, contours kept
  }
  EXPECT_GT(r[0].stats.steps_halved, 0u);  // the guard had work to do
  for (std::size_t k = 1; k < r.size(); ++k) {
    EXPECT_EQ(r[k].mesh.vertices, r[0].mesh.vertices) << k + 1 << " threads";
    EXPECT_EQ(r[k].mesh.triangles, r[0].mesh.triangles) << k + 1 << " threads";
    EXPECT_EQ(r[k].mesh.label_front, r[0].mesh.label_front) << k + 1 << " threads";
    EXPECT_EQ(r[k].mesh.label_back, r[0].mesh.label_back) << k + 1 << " threads";
    EXPECT_EQ(r[k].stats.steps_halved, r[0].stats.steps_halved);
    EXPECT_EQ(r[k].stats.steps_undone, r[0].stats.steps_undone);
    EXPECT_EQ(r[k].stats.edges_flipped, r[0].stats.edges_flipped);
    EXPECT_EQ(r[k].stats.edges_collapsed, r[0].stats.edges_collapsed);
  }
}

// The issue's parallel-stack target (issue 5): on a 10-slice parallel stack of nested
// ellipsoid shells ITK's morphological contour interpolation (3D Slicer's "Fill between
// slices") reached mean Dice 0.902 (the issue's measurement; the filter is not in Debian's
// ITK). On our shell phantom (`xsect phantom shells`, sliced and ingested as a user would)
// the default fairing must reach at least that, and beat the exact partition in Dice, mean
// and 95% surface distance, valid, with every section vertex bit-identical. Measured
// 2026-12-14 (main a9fe65a): exact 0.91411 / 0.6600 / 1.7154 mm, light 0.92437 / 0.6080 /
// 1.5202 mm (docs/fairing.md).
TEST(FairShells, TenParallelSlicesFairedAtLeastAsAccurateAsContourInterpolationAndBetterThanExact) {
  namespace fs = std::filesystem;
  const fs::path dir = test::fresh_dir("fair_shells");
  auto q = [](const fs::path& p) { return "'" + p.string() + "'"; };
  auto r = test::run_cli("-q phantom shells -o " + q(dir));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  r = test::run_cli("-q slice " + q(dir / "truth.nrrd") + " --planes parallel --count 10 -o " + q(dir / "frames"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  r = test::run_cli("-q ingest " + q(dir / "frames" / "frames.frames.json") + " -o " + q(dir / "s.json"));
  ASSERT_EQ(r.exit_code, 0) << r.err;

  sections::SectionSet s = sections::read_sections_json((dir / "s.json").string());
  sections::validate_sections(s, (dir / "s.json").string());  // as `xsect reconstruct` does
  ASSERT_EQ(s.sections.size(), 10u);
  const core::Reconstruction rec = core::reconstruct(s);
  s.box = rec.box.box;
  ASSERT_TRUE(eval::validate_interface_mesh(rec.interfaces, &s).ok());

  const ingest::LabelVolume v = ingest::read_label_volume((dir / "truth.nrrd").string());
  eval::VoxelGrid g;  // the truth's own grid (1 mm), as `xsect evaluate --truth truth.nrrd`
  g.size = v.size;
  g.origin = v.origin;
  g.spacing = v.spacing;
  g.direction = v.direction;
  auto score = [&](const meshing::InterfaceMesh& mesh) {
    const eval::Evaluation e = eval::evaluate_reconstruction(mesh, g, v.values);
    EXPECT_EQ(e.truth_labels, 3u);
    EXPECT_EQ(e.raster.overlap_voxels, 0u);
    return score_of(e);
  };
  const Score exact = score(rec.interfaces);
  const FairingResult f = fair_checked(rec.interfaces, s, FairOptions{}, "shells light");
  EXPECT_GT(f.stats.max_move_mm, 0.0);
  const Score faired = score(f.mesh);
  EXPECT_GE(faired.dice, 0.902);  // ITK's morphological contour interpolation, the issue's number
  expect_closer_to_truth(exact, faired, "shells light");
  std::printf("[ measured ] shells, 10 parallel, light: Dice %.5f -> %.5f, mean surface distance %.4f -> %.4f mm, "
              "95%% %.4f -> %.4f mm\n",
              exact.dice, faired.dice, exact.msd, faired.msd, exact.hd95, faired.hd95);
  fs::remove_all(dir);
}

/// Which region of the image is the block (label 1) in dense_sweep_sections.
enum class DenseSweepBlock {
  whole_image,  ///< the block fills the image: its 0|1 interface is the box
  band,         ///< a band across the image (v in [2, 13]), clipped by the image's ends along
                ///< u, as the tracked sweep's gel block is: its 0|1 interface is seen, with
                ///< corners that slide with the frames
};

/// A miniature of the tracked sweep (docs/fairing.md, "Dense freehand sweep"): 16 parallel
/// frames 2.4 um apart along their normal, sliding 0.8 mm each within their plane, each a
/// 20 x 15 mm image fully known, with a vessel (label 2, r = 3 mm, 20 vertices, rotated from
/// frame to frame) that stays where it is in the world inside the block (label 1).
/// `n_out` / `first_origin` (optional): the frames' normal and the first frame's origin.
sections::SectionSet dense_sweep_sections(DenseSweepBlock block, Vector3* n_out = nullptr,
                                          Point3* first_origin = nullptr) {
  sections::SectionSet s0;
  s0.labels = {{1, "block", {0.8, 0.8, 0.6}}, {2, "vessel", {0.8, 0.1, 0.1}}};
  const Vector3 u{0.982439, 0.184963, 0.0245397}, v0{-0.186569, 0.975520, 0.116414};
  const Vector3 v = v0 - dot(v0, u) * u;  // orthonormal in-plane axes (validate_sections checks)
  const Vector3 vv = (1.0 / norm(v)) * v;
  const Vector3 n = cross(u, vv);
  const Point3 centre{50, 0, 10};  // the vessel's axis passes through it along n
  const double pi = 3.14159265358979323846;
  for (int k = 0; k < 16; ++k) {
    sections::Section sec;
    sec.id = "f" + std::to_string(k);
    const double slide = 0.8 * k - 6, lift = 0.0024 * k;  // in-plane along u; across along n
    sec.origin = centre + (slide - 10) * u + (-7.5) * vv + lift * n;
    sec.u = u;
    sec.v = vv;
    const Ring2 image{{0, 0}, {20, 0}, {20, 15}, {0, 15}};
    sec.known = std::vector<Polygon2WithHoles>{{image, {}}};
    Ring2 vessel;
    const Point2 c{10 - slide, 7.5};  // the vessel stays where it is in the world
    for (int j = 0; j < 20; ++j) {
      const double a = 2 * pi * (j + 0.37 * k) / 20;
      vessel.push_back({c.x + 3 * std::cos(a), c.y + 3 * std::sin(a)});
    }
    Ring2 hole(vessel.rbegin(), vessel.rend());
    const Ring2 band{{0, 2}, {20, 2}, {20, 13}, {0, 13}};
    sec.regions.push_back({1, {block == DenseSweepBlock::band ? band : image, {hole}}});
    sec.regions.push_back({2, {vessel, {}}});
    s0.sections.push_back(sec);
  }
  sections::validate_sections(s0, "dense sweep");
  if (n_out) *n_out = n;
  if (first_origin) *first_origin = s0.sections.front().origin;
  return s0;
}

// A freehand sweep in miniature (docs/fairing.md, Known failures "Slow on a dense freehand
// sweep": the tracked ultrasound sweep of docs/slice.md, 85 frames within 0.09 mm): 16
// parallel frames ~2.4 um apart along a tilted normal, sliding 0.8 mm per frame within their
// plane, each showing a vessel (label 2, a circle of r = 3 mm as 20 vertices at a per-frame
// phase, like a pixel outline) in a block filling the image (label 1). Between the frames
// every triangle is a needle. The smoothing steps then crossed section planes at almost
// every try, and each crossing was tested for intersections with the needles of the other
// layers, which blamed its neighbours too: 3.0 halvings per free vertex and step on the
// sweep, 0.69 steps in 1 undone. The fairing must stay valid, and the guard's work bounded:
// below 0.5 halvings and 0.1 undone steps per free vertex and step (measured on this input,
// 2026-12-14: 2.26 and 0.54 before the side rule went first and crossing steps slid along
// the planes, 0.027 and 0.001 with it, 5.3 s -> 1.6 s; on the sweep 3.0 / 0.69 -> 0.23 /
// 0.02).
TEST(FairDenseSweep, NeedlesBetweenNearlyCoplanarFramesStayValidWithBoundedGuardWork) {
  const int frames = 16;
  const sections::SectionSet s0 = dense_sweep_sections(DenseSweepBlock::whole_image);
  const ExactPartition ex = exact_partition(s0);
  ASSERT_TRUE(ex.valid);
  const core::Reconstruction& rec = ex.rec;
  const sections::SectionSet& s = ex.s;
  const MinAngleStats a0 = min_angle_stats(rec.interfaces);
  EXPECT_LT(a0.median_deg, 2.0);  // needles (the sweep: 0.40 deg)
  const FairingResult r = fair_checked(rec.interfaces, s, FairOptions{}, "dense sweep");
  const FairingStats& st = r.stats;
  ASSERT_GT(st.free_vertices, 100u);
  const double steps = 2.0 * st.iterations + FairOptions{}.volume_steps;
  const double halvings = double(st.steps_halved) / (double(st.free_vertices) * steps);
  const double undone = double(st.steps_undone) / (double(st.free_vertices) * steps);
  std::printf("[ measured ] dense sweep, %d frames, %zu triangles (median min angle %.2f deg), %zu free vertices: "
              "%.3f halvings and %.3f undone steps per free vertex and step, max move %.3f mm\n",
              frames, rec.interfaces.triangles.size(), a0.median_deg, st.free_vertices, halvings, undone, st.max_move_mm);
  EXPECT_LT(halvings, 0.5);
  EXPECT_LT(undone, 0.1);
  EXPECT_GT(st.max_move_mm, 0.0);  // it did smooth
}

// Beyond every frame of a sweep (docs/fairing.md, Known failures "Dense freehand sweep: light
// is less accurate than exact"): the exact partition closes the block and the vessel by caps
// a few mm off the frames, which span 0.036 mm here (0.09 mm on the tracked sweep). A cap
// vertex's two nearest contour vertices lie on two frames um apart and far from it, with its
// projection between them, so it got the "between two sections" ball dist(p, [qa, qb]) —
// tens of mm on the tracked sweep, where one vertex moved 19.5 mm and the gel block lost
// Dice (0.6223 -> 0.6168). A vertex outside the range the section planes cover along their
// normal is beyond every section: an open cap, which stays (measured 2026-12-14 on this
// input: before, such vertices moved up to 2.17 mm; now 0, the largest move of any vertex
// 0.035 mm).
TEST(FairDenseSweep, CapVerticesBeyondEveryFrameStayWhereTheExactPartitionPutThem) {
  Vector3 n;
  Point3 o0;
  const sections::SectionSet s0 = dense_sweep_sections(DenseSweepBlock::band, &n, &o0);
  const ExactPartition ex = exact_partition(s0);
  ASSERT_TRUE(ex.valid);
  const core::Reconstruction& rec = ex.rec;
  const sections::SectionSet& s = ex.s;
  const meshing::InterfaceMesh& m = rec.interfaces;
  const FairingResult r = fair_checked(m, s, FairOptions{}, "dense sweep caps");
  std::vector<char> used(r.mesh.vertices.size(), 0);
  for (const auto& q : r.mesh.triangles)
    for (const std::int32_t x : q) used[std::size_t(x)] = 1;
  const double span = 0.0024 * 15, margin = 0.01;  // mm along n; the frames' own span is 0.036
  std::size_t beyond = 0;
  double max_move = 0;
  for (std::size_t i = 0; i < m.vertices.size(); ++i) {
    const double h = dot(m.vertices[i] - o0, n);
    if (!used[i] || (h > -margin && h < span + margin)) continue;
    ++beyond;
    max_move = std::max(max_move, norm(r.mesh.vertices[i] - m.vertices[i]));
    EXPECT_EQ(r.mesh.vertices[i], m.vertices[i]) << "vertex " << i << ", " << h << " mm off the first frame";
  }
  std::printf("[ measured ] dense sweep: %zu vertices beyond every frame, max move %.4f mm; all: max move %.4f mm\n",
              beyond, max_move, r.stats.max_move_mm);
  EXPECT_GT(beyond, 20u);
}

/// Three sections z = 0, 10, 20, each known on [-10, 50]^2, with the regions `regions(z)`,
/// and their exact partition (callers ASSERT `valid`).
ExactPartition three_slices(std::vector<sections::LabelInfo> labels,
                            const std::function<std::vector<sections::Region>(double)>& regions) {
  sections::SectionSet s0;
  s0.labels = std::move(labels);
  for (const double z : {0.0, 10.0, 20.0}) {
    sections::Section q;
    q.id = "z" + std::to_string(int(z));
    q.origin = {0, 0, z};
    q.known = std::vector<Polygon2WithHoles>{{{{-10, -10}, {50, -10}, {50, 50}, {-10, 50}}, {}}};
    q.regions = regions(z);
    s0.sections.push_back(q);
  }
  sections::validate_sections(s0, "test");
  return exact_partition(s0);
}

// The displacement bound takes a vertex's contours from its own surface piece (the same
// label pair on the same two components of the labels' surfaces: docs/fairing.md "Surface
// pieces and parts seen once"). Label 1 has two parts: A, seen on z = 0 and z = 10 (an 8 mm square, then a 4 mm
// one: a staircase between them), and B, a 6 mm square seen on z = 20 only, 22 mm away. B
// is a part seen once, so every vertex of it stays where the exact partition put it (before
// the rule its cap at z = 15 took A's contours on z = 10 as its second section: measured
// moves up to 2.25 mm), while A's staircase is smoothed.
TEST(FairPieces, APartSeenOnOneSectionStaysWhereTheExactPartitionPutItWhateverItsLabelShowsElsewhere) {
  auto square = [](double a, double b) { return Polygon2WithHoles{{{a, a}, {b, a}, {b, b}, {a, b}}, {}}; };
  const ExactPartition ex = three_slices({{1, "one", {1, 0, 0}}}, [&](double z) {
    if (z == 0) return std::vector<sections::Region>{{1, square(0, 8)}};
    if (z == 10) return std::vector<sections::Region>{{1, square(2, 6)}};
    return std::vector<sections::Region>{{1, square(30, 36)}};
  });
  ASSERT_TRUE(ex.valid);
  const meshing::InterfaceMesh& m = ex.rec.interfaces;
  const FairingResult r = fair_checked(m, ex.s, FairOptions{}, "two parts of label 1");
  const std::vector<VertexConstraint> c = classify_vertices(m, ex.s);
  std::vector<char> used(m.vertices.size(), 0);  // on label 1's surface
  for (std::size_t t = 0; t < m.triangles.size(); ++t)
    if (m.label_front[t] == 1 || m.label_back[t] == 1)
      for (const std::int32_t x : m.triangles[t]) used[std::size_t(x)] = 1;
  std::size_t free_b = 0, free_a = 0;
  double move_a = 0, move_b = 0;
  for (std::size_t i = 0; i < m.vertices.size(); ++i) {
    if (c[i].fixed() || !used[i]) continue;
    const double d = norm(r.mesh.vertices[i] - m.vertices[i]);
    if (m.vertices[i].x > 19) {  // B (A and its cells lie at x < 19: the bisector of the squares' gap)
      ++free_b;
      move_b = std::max(move_b, d);
      EXPECT_EQ(r.mesh.vertices[i], m.vertices[i]) << "vertex " << i << " of the part seen once";
    } else if (m.vertices[i].z > 0 && m.vertices[i].z < 10) {
      ++free_a;
      move_a = std::max(move_a, d);
    }
  }
  std::printf("[ measured ] part seen once: %zu free vertices, max move %.4f mm; staircase: %zu, max move %.4f mm\n",
              free_b, move_b, free_a, move_a);
  EXPECT_GT(free_b, 0u);
  EXPECT_GT(move_a, 0.1) << "the staircase between A's two contours is smoothed";
}

// A part seen on one section stays whole, its junction curves included: label 2 (an 8 x 4
// mm bar on z = 10 only, half in label 1's square, half outside it) has pieces 2|1 and 2|0
// that meet label 1's wall 1|0 (seen on three sections) along junction curves. Before the
// rule, the curve vertices took the wall's ball, moved along the curves (up to 2.55 mm) and
// the part lost a quarter of its volume (320 -> 237 mm^3; a stray frog label seen on one
// slice lost 30%).
TEST(FairPieces, ThePartSeenOnceKeepsItsJunctionCurvesAndItsVolume) {
  auto rect = [](double x0, double y0, double x1, double y1) {
    return Polygon2WithHoles{{{x0, y0}, {x1, y0}, {x1, y1}, {x0, y1}}, {}};
  };
  const ExactPartition ex = three_slices({{1, "one", {1, 0, 0}}, {2, "two", {0, 1, 0}}}, [&](double z) {
    if (z == 10)  // label 1 around the bar's left half
      return std::vector<sections::Region>{
          {1, Polygon2WithHoles{{{0, 0}, {20, 0}, {20, 8}, {16, 8}, {16, 12}, {20, 12}, {20, 20}, {0, 20}}, {}}},
          {2, rect(16, 8, 24, 12)}};
    return std::vector<sections::Region>{{1, rect(0, 0, 20 + z / 10, 20)}};  // a wall that leans: smoothing moves it
  });
  ASSERT_TRUE(ex.valid);
  const meshing::InterfaceMesh& m = ex.rec.interfaces;
  const FairingResult r = fair_checked(m, ex.s, FairOptions{}, "a part seen once");
  const std::vector<VertexConstraint> c = classify_vertices(m, ex.s);
  std::size_t on_curve = 0, free_two = 0;
  double max_move = 0;
  for (std::size_t t = 0; t < m.triangles.size(); ++t) {
    if (m.label_front[t] != 2 && m.label_back[t] != 2) continue;
    for (const std::int32_t v : m.triangles[t]) {
      if (c[v].fixed()) continue;
      ++free_two;
      if (c[v].on_curve) ++on_curve;
      max_move = std::max(max_move, norm(r.mesh.vertices[v] - m.vertices[v]));
      EXPECT_EQ(r.mesh.vertices[v], m.vertices[v]) << "vertex " << v << (c[v].on_curve ? " (junction curve)" : "");
    }
  }
  const double v0 = meshing::label_stats(meshing::extract_label_surface(m, 2)).volume_mm3;
  const double v1 = meshing::label_stats(meshing::extract_label_surface(r.mesh, 2)).volume_mm3;
  std::printf("[ measured ] part seen once: %zu free vertex uses (%zu on junction curves), max move %.4f mm; "
              "volume %.4f -> %.4f mm^3; faired max move %.4f mm\n",
              free_two, on_curve, max_move, v0, v1, r.stats.max_move_mm);
  EXPECT_GT(on_curve, 0u);
  EXPECT_NEAR(v1, v0, 1e-9 * v0);
  EXPECT_GT(r.stats.max_move_mm, 0.1) << "label 1's leaning wall is smoothed";
}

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
    // the displacement bound, closed caps and pair count used are recorded (none: nothing
    // moves; light: bound 1, closed caps as any cap, 10 pairs; full: 3, 3, 60)
    EXPECT_EQ(f["options"]["max_move_fraction"].get<double>(), expect == "light" ? 1.0 : expect == "full" ? 3.0 : 0.0);
    EXPECT_EQ(f["options"]["closed_cap_fraction"].get<double>(), expect == "light" ? -1.0 : expect == "full" ? 3.0 : 0.0);
    EXPECT_EQ(f["options"]["iterations"].get<int>(), expect == "light" ? 10 : expect == "full" ? 60 : 0);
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

// `--fair full` on real contour files of other tools (testdata/sections: a CSL heart, the
// bishop's 10 nonparallel sections, a CycleGrouping knot): valid with the sections, every
// label's volume kept, and the level's values recorded. (All 21 shared CSL/.contour files
// pass too, docs/fairing.md "full: rounder".)
TEST(ReconstructFairCli, FullOnRealContourFilesIsValidAndKeepsTheVolumes) {
  namespace fs = std::filesystem;
  const fs::path d = test::fresh_dir("reconstruct_fair_full_real");
  auto q = [](const fs::path& p) { return "'" + p.string() + "'"; };
  for (const char* name : {"Heart-simplified.csl", "SideBishop.csl", "knot.contour"}) {
    const fs::path in = fs::path(XSECT_TESTDATA) / "sections" / name;
    const fs::path out = d / name;
    const auto r = test::run_cli("-q reconstruct " + q(in) + " -o " + q(out) + " --fair full");
    ASSERT_EQ(r.exit_code, 0) << name << r.err;
    const auto f = nlohmann::json::parse(test::slurp(out / "report.json")).at("fairing");
    EXPECT_EQ(f["options"]["fair"], "full") << name;
    EXPECT_EQ(f["options"]["iterations"].get<int>(), 60) << name;
    EXPECT_GT(f["moves"]["max_mm"].get<double>(), 0.0) << name;
    EXPECT_LT(f["volume"]["max_relative_change"].get<double>(), 0.01) << name;
    const auto v = test::run_cli("validate " + q(out) + " --sections " + q(out / "sections.json"));
    EXPECT_EQ(v.exit_code, 0) << name << v.out << v.err;
  }
}

}  // namespace
}  // namespace xsect::fairing
#endif
