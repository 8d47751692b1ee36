// xsect::core::reconstruct on the issue's scenes: partial sections (the paper's Fig. 7 and
// Fig. 10 set-ups), a label in one section only, both extension speeds, the four sphere
// phantom families, a seeded randomized stress test and the shared CSL/.contour files.
// Every reconstruction must pass eval::validate_interface_mesh with the sections and leave no
// rounding defect; scenes with convex known regions are also compared with a plain-double
// evaluator of DESIGN §2 on a grid, away from interfaces.
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <random>
#include <set>

#include "common/design_reference.h"
#include "xsect/common/errors.h"
#include "xsect/core/reconstruct.h"
#include "xsect/eval/sphere_phantom.h"
#include "xsect/eval/validate_output.h"
#include "xsect/meshing/label_stats.h"
#include "xsect/sections/io.h"
#include "xsect/sections/validate.h"

namespace xsect::core {
namespace {

using sections::Label;
using sections::Section;
using sections::SectionSet;

using xsect::test::compare_on_grid;

constexpr double kPi = 3.14159265358979323846;

bool slow_enabled() { return std::getenv("XSECT_SLOW") != nullptr; }

Ring2 ngon(Point2 c, double r, int n, double phase = 0.1) {
  Ring2 out;
  for (int i = 0; i < n; ++i) {
    const double a = phase + 2 * kPi * i / n;
    out.push_back({c.x + r * std::cos(a), c.y + r * std::sin(a)});
  }
  return out;
}
Ring2 rect(double x0, double y0, double x1, double y1) { return {{x0, y0}, {x1, y0}, {x1, y1}, {x0, y1}}; }

Section section(std::string id, Point3 o, Vector3 u, Vector3 v) {
  Section s;
  s.id = std::move(id);
  s.origin = o;
  s.u = u;
  s.v = v;
  return s;
}

SectionSet make_set(std::vector<Section> secs, std::optional<Box3> box) {
  SectionSet s;
  for (int l = 1; l <= 15; ++l) s.labels.push_back({l, "l" + std::to_string(l), {0.5, 0.5, 0.5}});
  s.box = box;
  s.sections = std::move(secs);
  sections::validate_sections(s, "test");
  return s;
}

/// Returns whether the reconstruction was valid (failures are added either way).
bool expect_valid(const Reconstruction& r, const SectionSet& s, const std::string& what = {},
                  bool may_be_empty = false) {
  const eval::ValidationResult v = eval::validate_interface_mesh(r.interfaces, &s);
  int shown = 0;
  for (const auto& i : v.issues)
    if (shown++ < 10) ADD_FAILURE() << what << ": " << i.check << " " << i.where << ": " << i.message;
  for (const auto& d : r.stats.rounding_defects)
    if (shown++ < 20) ADD_FAILURE() << what << ": rounding: " << d;
  if (!may_be_empty) {
    EXPECT_GT(r.interfaces.triangles.size(), 0u) << what;
  }
  return v.issues.empty() && r.stats.rounding_defects.empty() && (may_be_empty || !r.interfaces.triangles.empty());
}

// ---------- scenes ----------

/// The paper's Fig. 10: one full slice, two half-plane slices, two partial side slices of
/// another label.
SectionSet fig10() {
  auto full = section("full", {0, 0, 0}, {1, 0, 0}, {0, 1, 0});
  full.regions.push_back({1, {ngon({0, 0}, 5, 24), {}}});
  auto half1 = section("half_y", {0, 0, 0}, {1, 0, 0}, {0, 0, 1});  // plane y = 0, known x >= 0
  half1.known = std::vector<Polygon2WithHoles>{{rect(0, -9.5, 9.5, 9.5), {}}};
  half1.regions.push_back({1, {rect(0, -3, 4, 3), {}}});
  auto half2 = section("half_x", {0, 0, 0}, {0, 1, 0}, {0, 0, 1});  // plane x = 0, known y <= 0
  half2.known = std::vector<Polygon2WithHoles>{{rect(-9.5, -9.5, 0, 9.5), {}}};
  half2.regions.push_back({1, {rect(-4, -3, 0, 3), {}}});
  auto side1 = section("side_p", {7, 0, 0}, {0, 1, 0}, {0, 0, 1});
  side1.known = std::vector<Polygon2WithHoles>{{rect(-2, -2, 2, 2), {}}};
  side1.regions.push_back({2, {rect(-1, -1, 1, 1), {}}});
  auto side2 = section("side_m", {-7, 0, 0}, {0, 1, 0}, {0, 0, 1});
  side2.known = std::vector<Polygon2WithHoles>{{rect(-2, -2, 2, 2), {}}};
  side2.regions.push_back({2, {rect(-1.5, -0.5, 0.5, 1.5), {}}});
  return make_set({full, half1, half2, side1, side2}, Box3{{-10, -10, -10}, {10, 10, 10}});
}

TEST(ReconstructScenes, PaperFig10FullHalfAndSideSlicesAreValidAndMatchTheFronts) {
  const SectionSet s = fig10();
  for (double w : {1.0, 0.5}) {
    ReconstructOptions opt;
    opt.extension_speed = w;
    const Reconstruction r = reconstruct(s, opt);
    expect_valid(r, s, "w=" + std::to_string(w));
    EXPECT_GT(compare_on_grid(r, s, w, 12, 1e-6), 1000);
    EXPECT_EQ(meshing::labels_in(r.interfaces).size(), 2u);
  }
}

TEST(ReconstructScenes, FloatingPartialPatchInsideTheBoxGrowsItsWedgeForBothSpeeds) {
  auto p = section("patch", {0, 0, 0.3}, {1, 0, 0}, {0, 1, 0});
  p.known = std::vector<Polygon2WithHoles>{{rect(-2, -2, 2, 2), {}}};
  p.regions.push_back({1, {rect(-1, -1, 1.2, 1), {}}});
  p.regions.push_back({2, {rect(1.2, -1, 2, 1), {}}});  // touches the known boundary
  const SectionSet s = make_set({p}, Box3{{-5, -5, -5}, {5, 5, 5}});
  double vol[2] = {0, 0};
  int k = 0;
  for (double w : {1.0, 0.5}) {
    ReconstructOptions opt;
    opt.extension_speed = w;
    const Reconstruction r = reconstruct(s, opt);
    expect_valid(r, s, "w=" + std::to_string(w));
    EXPECT_GT(compare_on_grid(r, s, w, 14, 1e-6), 2000);
    vol[k++] = meshing::label_stats(meshing::extract_label_surface(r.interfaces, 2)).volume_mm3;
  }
  EXPECT_GT(vol[0], vol[1]);  // label 2 touches K's edge: the slower front extrapolates less
}

TEST(ReconstructScenes, LabelPresentInOneSectionOnlyClosesBetweenTheSections) {
  auto lo = section("lo", {0, 0, -1}, {1, 0, 0}, {0, 1, 0});
  lo.regions.push_back({1, {ngon({0, 0}, 2, 20), {}}});
  auto hi = section("hi", {0, 0, 1}, {1, 0, 0}, {0, 1, 0});
  hi.regions.push_back({1, {ngon({-1, 0}, 1.5, 20), {}}});
  hi.regions.push_back({2, {ngon({1.8, 0}, 0.6, 12), {}}});
  const SectionSet s = make_set({lo, hi}, Box3{{-4, -4, -3}, {4, 4, 3}});
  const Reconstruction r = reconstruct(s);
  expect_valid(r, s);
  EXPECT_GT(compare_on_grid(r, s, 0.5, 14, 1e-6), 2000);
  const auto st2 = meshing::label_stats(meshing::extract_label_surface(r.interfaces, 2));
  EXPECT_EQ(st2.components, 1u);
  EXPECT_GT(st2.volume_mm3, 0);
}

TEST(ReconstructScenes, FifteenLabelFullSectionGivesTwoPiecesPerSectionAndLabelCells) {
  auto z = section("z", {0, 0, 0}, {1, 0, 0}, {0, 1, 0});
  for (int i = 0; i < 15; ++i) z.regions.push_back({i + 1, {ngon({-7.5 + i, 0}, 0.45, 10), {}}});
  const SectionSet s = make_set({z}, Box3{{-9, -3, -2}, {9, 3, 2}});
  const Reconstruction r = reconstruct(s);
  expect_valid(r, s);
  EXPECT_EQ(r.stats.pieces, 6u + 2u);
  EXPECT_GT(r.stats.label_cells, r.stats.diagram_cells);
  EXPECT_EQ(meshing::labels_in(r.interfaces).size(), 15u);
}

// An input contour vertex exactly inside a straight run of its contour (as in
// contours_ctr/chick_sparse.contour plane1, mug.contour, chick_dense.contour) must be a mesh
// vertex: the convex image polygons drop it, conform_mesh puts it back.
TEST(ReconstructScenes, ContourVertexInsideStraightRunIsAMeshVertex) {
  // (0, -1) and (3, 0) on the outer ring, (0, 0.5) on the hole: each between two collinear
  // neighbours.
  const Ring2 outer{{-2, -1}, {0, -1}, {2, -1}, {2, 1}, {3, 0}, {4, -1}, {4, 2}, {-2, 2}};
  const Ring2 hole{{-1, -0.5}, {-1, 0.5}, {0, 0.5}, {1, 0.5}, {1, -0.5}};
  const Box3 box{{-5, -5, -5}, {6, 5, 5}};
  {
    auto z = section("z", {0, 0, 0}, {1, 0, 0}, {0, 1, 0});
    z.regions.push_back({1, {outer, {hole}}});
    const SectionSet s = make_set({z}, box);
    expect_valid(reconstruct(s), s, "axial");
  }
  {  // oblique frame (v not exactly unit): the vertices are lifted exactly like the cells'
    auto z = section("z", {0.1, 0.2, 0.3}, {1, 0, 0}, {0, 0.6, 0.8});
    z.regions.push_back({1, {outer, {}}});
    const SectionSet s = make_set({z}, box);
    expect_valid(reconstruct(s), s, "oblique");
  }
}

// Known failure (not a straight-run vertex; also on main before the fix above): a hole on an
// oblique frame. Edges of the hole are "not covered by mesh edges": the mesh has two distinct
// exact vertices within 1e-16 of the hole corner (1, -0.5) on the wall s = 1 (a sliver
// triangle between them). Not diagnosed (docs/core.md, Known failures).
// Two orthogonal sections whose contours each have an edge on the plane x = 1 (one along
// z, one along y): on that plane the two walls are one interface group, and the two kept
// contour edges cross at (1, 0, 0), on the line where the sections meet, a point that is no
// vertex of either. Formerly an internal error ("boundary segments cross in the CDT"),
// found on the frog sliced by 3 orthogonal 3 mm frames; conform now splits both edges at
// the crossing. Symmetric and asymmetric triangles.
TEST(ReconstructScenes, ContourEdgesOfTwoSectionsCrossingOnOnePrismPlaneAreSplit) {
  const Box3 box{{-4, -4, -4}, {5, 4, 4}};
  for (const auto& [a, b] : {std::pair<Ring2, Ring2>{{{1, -1}, {3, 0}, {1, 1}}, {{1, -1}, {3, 0}, {1, 1}}},
                             std::pair<Ring2, Ring2>{{{1, -0.5}, {3.3, 0.2}, {1, 1.7}}, {{1, -1.3}, {2.6, -0.4}, {1, 0.9}}}}) {
    Section y0 = section("y0", {0, 0, 0}, {1, 0, 0}, {0, 0, 1});
    y0.regions.push_back({1, {a, {}}});
    Section z0 = section("z0", {0, 0, 0}, {1, 0, 0}, {0, 1, 0});
    z0.regions.push_back({1, {b, {}}});
    const SectionSet s = make_set({y0, z0}, box);
    const Reconstruction r = reconstruct(s);
    expect_valid(r, s, "crossing contour edges");
    bool has_crossing = false;  // the crossing point is a mesh vertex
    for (const auto& v : r.interfaces.vertices) has_crossing = has_crossing || (v == Point3{1, 0, 0});
    EXPECT_TRUE(has_crossing);
  }
}

TEST(ReconstructScenes, HoleOnObliqueFrameIsInterpolated) {
  auto z = section("z", {0.1, 0.2, 0.3}, {1, 0, 0}, {0, 0.6, 0.8});
  z.regions.push_back({1, {{{-2, -1}, {4, -1}, {4, 2}, {-2, 2}}, {{{-1, -0.5}, {-1, 0.5}, {1, 0.5}, {1, -0.5}}}}});
  const SectionSet s = make_set({z}, Box3{{-5, -5, -5}, {6, 5, 5}});
  expect_valid(reconstruct(s), s);
}

// ---------- sphere phantoms ----------

void phantom_case(eval::PlaneFamily f, int count, int segments) {
  eval::SpherePhantomOptions po;
  po.planes = f;
  po.count = count;
  po.segments = segments;
  SectionSet s = eval::make_sphere_phantom_sections(eval::default_sphere_phantom(), po);
  sections::validate_sections(s, "phantom");
  ReconstructOptions opt;
  opt.threads = 2;
  const auto t0 = std::chrono::steady_clock::now();
  const Reconstruction r = reconstruct(s, opt);
  const double sec = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::cout << "[phantom " << eval::to_string(f) << "] " << r.stats.sections << " sections, "
            << r.stats.input_vertices << " vertices, " << r.stats.pieces << " pieces, "
            << r.stats.diagram_cells << " cells, " << r.stats.label_cells << " label cells, "
            << r.stats.output_triangles << " triangles, " << sec << " s\n";
  expect_valid(r, s, eval::to_string(f));
}

TEST(ReconstructScenes, SpherePhantomParallelStackIsValid) { phantom_case(eval::PlaneFamily::parallel, 5, 16); }
// Contour vertices of the three planes on their common lines differ by ~1e-16 (the input's
// cos/sin): rounding made slivers there, repaired on the doubles (docs/core.md, rounding).
TEST(ReconstructScenes, SpherePhantomOrthogonalPlanesAreValid) { phantom_case(eval::PlaneFamily::orthogonal, 3, 16); }
TEST(ReconstructScenes, SpherePhantomObliquePlanesAreValid) { phantom_case(eval::PlaneFamily::oblique, 4, 12); }
// Orthogonal planes with 9 or 13 segments per circle (found by a sweep of the CLI over plane
// families and sizes, 2026-12-14): two circle polygons cross next to a third's vertex, so the
// input has contour edges ~5e-15 mm long. The mesh was right, but the validator's coverage
// walk took the mesh vertices at both ends of such an edge as starts and never followed the
// mesh edge between them ("not covered (covered up to t = 0)"; meshing::walk_contour_edge,
// tests/meshing/contour_walk_test.cpp).
TEST(ReconstructScenes, SpherePhantomOrthogonalPlanesWithContourEdgesShorterThanTheOutputPrecisionAreValid) {
  for (int segments : {9, 13}) phantom_case(eval::PlaneFamily::orthogonal, 3, segments);
}
// With 14 segments (same sweep) the rounding left a flat pocket: label 8's layer ~2.5e-14 mm
// thick between labels 0 and 12, where the three planes' contour vertices on their common
// lines differ by that much, became two coincident triangles of opposite orientation (0|8
// and 12|8 at (10 - 2.5e-14, -20, 72.4643)), and no edit among their vertices lowered the
// defect count. The repair now fuses such a pair into one 0|12 triangle, as its last
// candidate (rounding.cpp, fuse()).
TEST(ReconstructScenes, SpherePhantomOrthogonalPlanesWithAFlatPocketAfterRoundingAreValid) {
  phantom_case(eval::PlaneFamily::orthogonal, 3, 14);
}
// Formerly failing (same sweep): with 10 segments the rounding left two coincident
// triangles with the SAME orientation, 15 -> 13 and 13 -> 12 along their common normal
// ("triangles intersect after rounding: between labels 15 and 13 at (9.91792, -19.9179,
// 51.295) and between labels 13 and 12", two such pairs, all at z = 51.294972343518396,
// where the three planes' contour vertices on their common lines differ by ~1e-14 mm): the
// two faces of label 13's layer thinner than the doubles, like the 14-segment flat pocket
// but with label 13 in front of one face and behind the other. The fusion now takes both
// orientations: one 15 -> 12 triangle (rounding.cpp, fuse()).
TEST(ReconstructScenes, SpherePhantomOrthogonalPlanesWith10SegmentsIsValid) {
  phantom_case(eval::PlaneFamily::orthogonal, 3, 10);
}
// Formerly: a non-simple exterior skeleton face (pieces), then contour edges covered only
// part of the way (fixed by merging kept contour edges into maximal runs, conform).
TEST(ReconstructScenes, SpherePhantomFanFramesAreValid) { phantom_case(eval::PlaneFamily::fan, 4, 12); }

void default_size_phantom(eval::PlaneFamily f) {
  if (!slow_enabled()) GTEST_SKIP() << "set XSECT_SLOW=1 (ctest -L slow)";
  phantom_case(f, eval::default_plane_count(f), eval::default_segments(f));
}
TEST(ReconstructScenes, SLOW_SpherePhantomParallelAtDefaultSizeIsValid) { default_size_phantom(eval::PlaneFamily::parallel); }
TEST(ReconstructScenes, SLOW_SpherePhantomOrthogonalAtDefaultSizeIsValid) { default_size_phantom(eval::PlaneFamily::orthogonal); }
TEST(ReconstructScenes, SLOW_SpherePhantomObliqueAtDefaultSizeIsValid) { default_size_phantom(eval::PlaneFamily::oblique); }
TEST(ReconstructScenes, SLOW_SpherePhantomFanAtDefaultSizeIsValid) { default_size_phantom(eval::PlaneFamily::fan); }

// ---------- randomized stress ----------

Vector3 unit(Vector3 v) { return (1 / norm(v)) * v; }

/// A random scene: 1-4 planes (some coincident, near-coincident, or through a vertex of an
/// earlier section), full or partial known regions (convex, or nonconvex with a hole), and
/// random multi-label images of disjoint polygons inside K.
/// Coincident with an earlier section e (`kind` < 15 of the section's draws):
///   kind 0-3: exactly e's plane: e's origin and e's axes turned in the plane by kind x 90
///             degrees ((u, v), (v, -u), (-u, -v), (-v, u): u x v is the same doubles), so
///             the same-plane rule of validate_sections applies (the known regions of
///             such scenes overlap: rejected, InputError, unless the images agree there);
///   kind 4-7: e's origin, axes rebuilt from e's unit normal: u, v and the normal differ
///             from e's by ~1e-16 (different planes through one point) or, by chance, are
///             the same doubles (the same plane again);
///   kind 8-14: as 4-7, shifted by 1e-9 along the normal.
/// `legacy` = the generator before 2026-12-13 (kind 0-7 all rebuilt from the normal): the
/// scenes of the seeds kept as regression tests below.
SectionSet random_scene(unsigned seed, bool legacy = false) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> U(-1, 1);
  std::uniform_int_distribution<int> I(0, 99);
  const int ns = 1 + I(rng) % 4;
  std::vector<Section> secs;
  for (int i = 0; i < ns; ++i) {
    Vector3 n = unit({U(rng), U(rng), U(rng)});
    Point3 o{U(rng) * 2, U(rng) * 2, U(rng) * 2};
    const int kind = I(rng);
    std::optional<std::pair<Vector3, Vector3>> same_plane_axes;
    if (!secs.empty() && kind < 15) {  // coincident / near-coincident with an earlier plane
      const Section& e = secs[std::size_t(I(rng)) % secs.size()];
      n = unit(e.normal());
      o = e.origin + (kind < 8 ? 0.0 : 1e-9) * n;
      const Vector3 eu = e.u, ev = e.v;
      if (!legacy && kind < 4)
        same_plane_axes = kind == 0 ? std::pair{eu, ev}
                          : kind == 1 ? std::pair{ev, -1.0 * eu}
                          : kind == 2 ? std::pair{-1.0 * eu, -1.0 * ev}
                                      : std::pair{-1.0 * ev, eu};
    } else if (!secs.empty() && kind < 30 && !secs.back().regions.empty()) {  // through a vertex
      const Section& e = secs.back();
      o = e.to_world(e.regions[0].shape.outer[0]);
    }
    Vector3 a = std::abs(n.x) < 0.9 ? Vector3{1, 0, 0} : Vector3{0, 1, 0};
    const Vector3 u = same_plane_axes ? same_plane_axes->first : unit(cross(n, a));
    const Vector3 v = same_plane_axes ? same_plane_axes->second : cross(n, u);
    Section s = section("r" + std::to_string(i), o, u, v);
    const int kk = I(rng) % 3;
    double lo = -4, hi = 4;
    if (kk == 1) {
      lo = -2.5 - U(rng) * 0.5, hi = 2.5 + U(rng) * 0.5;
      s.known = std::vector<Polygon2WithHoles>{{ngon({0, 0}, hi, 5 + I(rng) % 5, U(rng)), {}}};
      lo = -hi * 0.6, hi = hi * 0.6;
    } else if (kk == 2) {  // nonconvex with a hole
      s.known = std::vector<Polygon2WithHoles>{
          {{{-3, -3}, {3, -3}, {3, 3}, {0, 0.5}, {-3, 3}}, {{{-2.5, -2.5}, {-2.5, -1.5}, {-1.5, -1.5}, {-1.5, -2.5}}}}};
      lo = -1, hi = 1;
    }
    const int nr = I(rng) % 4;
    for (int k = 0; k < nr; ++k) {
      const double x = lo + (hi - lo) * (k + 0.5) / nr;
      const double r = std::min(0.45 * (hi - lo) / nr, 0.9);
      const Label l = 1 + I(rng) % 3;
      if (kk == 2) s.regions.push_back({l, {ngon({x, -0.5}, r * 0.5, 3 + I(rng) % 8, U(rng)), {}}});
      else s.regions.push_back({l, {ngon({x, U(rng) * 0.5}, r, 3 + I(rng) % 8, U(rng)), {}}});
    }
    secs.push_back(std::move(s));
  }
  return make_set(std::move(secs), Box3{{-5, -5, -5}, {5, 5, 5}});
}

/// Seeds of random_scene (not legacy) that fail today: skipped by the stress ranges, kept as
/// DISABLED_ regression tests below (docs/core.md). Seeds 1-600 all passed or were refused
/// as input (measured 2026-12-13; seed 288 failed the validator's winding rule of 2026-12-14
/// until the rounding repair removed inverted pockets: Seed288InvertedPocketIsRepaired).
/// 2026-12-14 (session 9): 1862 and 2035 fixed; of 2331-2831 (run by hand), 2573 and 2719
/// failed (the session-9 merge base fails them too); fixed in session 10
/// (Seeds2573_2719AreValid). Session 10, seeds 2900-12000 run by hand: 9291 failed (main at
/// afdaa78 too); fixed by the rounding's third run (Seed9291IsValid). Of 12000-20000 (by
/// hand, h/seed9291), 12448 and 14748 failed (with the same bytes without the third run);
/// fixed in session 11 by the rounding's fourth run (Seeds12448_14748AreValid).
bool known_failing(unsigned seed) {
  static const std::set<unsigned> kFailing{};
  return kFailing.count(seed) > 0;
}

void stress(unsigned from, unsigned to, bool skip_known = true, bool legacy = false) {
  std::vector<unsigned> failed;
  for (unsigned seed = from; seed < to; ++seed) {
    if (skip_known && known_failing(seed)) continue;
    SectionSet s;
    try {
      s = random_scene(seed, legacy);
    } catch (const InputError&) {
      continue;  // a random scene the section validation rejects (e.g. two sections on one plane)
    }
    const Reconstruction r = reconstruct(s);
    if (!expect_valid(r, s, "seed " + std::to_string(seed), /*may_be_empty=*/true)) {  // label-0 scenes
      failed.push_back(seed);
      // XSECT_STRESS_DUMP=DIR writes each failing scene as DIR/seed_N.json, to reproduce it
      // with the CLI (`xsect reconstruct DIR/seed_N.json -o OUT --dump-stages`).
      if (const char* dir = std::getenv("XSECT_STRESS_DUMP"))
        sections::write_sections_json(s, std::string(dir) + "/seed_" + std::to_string(seed) + ".json");
    }
  }
  for (unsigned f : failed) std::cout << "[stress] failing seed " << f << "\n";
}

/// A legacy-generator scene whose output the validator accepts while the rounding report
/// keeps at most `defects` known defects (seeds 44 and 122 below).
void validates_with_known_defects(unsigned seed, std::size_t defects) {
  const SectionSet s = random_scene(seed, /*legacy=*/true);
  const Reconstruction r = reconstruct(s);
  const eval::ValidationResult v = eval::validate_interface_mesh(r.interfaces, &s);
  for (const auto& i : v.issues) ADD_FAILURE() << "seed " << seed << ": " << i.check << " " << i.where << ": " << i.message;
  EXPECT_GT(r.interfaces.triangles.size(), 0u);
  EXPECT_LE(r.stats.rounding_defects.size(), defects) << "seed " << seed;
}

// Formerly failing after rounding (degenerate/flipped triangles across a group boundary;
// self-intersections): repaired on the doubles now. Kept as regression tests (on the
// scenes they were found on: the legacy generator).
TEST(ReconstructStress, Seed10RoundingLeavesNoDefect) { stress(10, 11, false, true); }
TEST(ReconstructStress, Seed11IsValid) { stress(11, 12, false, true); }
TEST(ReconstructStress, Seed16HasNoSelfIntersection) { stress(16, 17, false, true); }

// Formerly failing (the repair removed a contour vertex/edge; seed 185: a contour vertex
// missing): pass since kept contour edges are merged into maximal runs (no cell-fragment
// vertices 1e-17 apart on the contours any more). Regression tests (legacy generator).
TEST(ReconstructStress, Seeds81_185InterpolateEveryContour) {
  for (unsigned s : {81u, 185u}) stress(s, s + 1, false, true);
}

// Seed 44 (legacy generator, 4 sections, 12 vertices merged by the rounding). Since
// 2026-12-14 (session 7) the repair meets the defects in a canonical order (independent of
// the diagram's insertion order), and on this scene that path repaired a triangle flipped
// against its exact plane by bending input contour edge (-0.131027, 0.558001,
// -1.20059)-(-0.178424, 0.755918, -1.01843) of section r2 ("not covered by mesh edges
// (covered up to t = 0.786)"). The repair now refuses every edit after which a covered
// input contour edge is no longer covered (the validator's rule, at half its precision), so
// the output validates and interpolates every contour (test below). The rounding report
// kept 1 flipped triangle between labels 0 and 2 at (-0.16827, 0.713518, -1.05746) that no
// single allowed edit improved, until the extended pass's trials (an edit applied whatever
// it does, then the defects it made repaired; kept when the count fell: rounding.cpp,
// trial()); no defect is left now.
TEST(ReconstructStress, Seed44OutputValidatesAndInterpolatesEveryContour) { validates_with_known_defects(44, 0); }
TEST(ReconstructStress, Seed44RepairLeavesNoDefect) { stress(44, 45, false, true); }

// Formerly failing (legacy generator): two sections on planes through one point whose
// normals differ by ~1e-16 (exactly different planes). The exact mesh was right: where the
// two planes cross a third section's contour edge they give two exact mesh vertices on it
// ~1e-17 apart, whose doubles land at the same (or swapped) position along the edge; the
// validator's coverage walk demanded strictly increasing positions ("contour edge ... not
// covered", up to t = 0.461 / 0.746). It now moves "forward" at its output precision.
TEST(ReconstructStress, Seeds108_115NearCoincidentPlanesInterpolateEveryContour) {
  for (unsigned s : {108u, 115u}) stress(s, s + 1, false, true);
}

// Formerly failing (legacy generator): three sections through one point whose axes differ by
// one ulp (normals 1e-17 to 6e-17 apart: exactly different planes, crossing in one line;
// r0 is empty, r1 and r2 partial with different images). Their exact partition has
// features ~1e-15 thick between the planes, which the nearest doubles cannot hold. The
// repair used to drop section r2's contour vertex (-0.565612, 0.307704, 0.187647) (a
// collapse onto it whose triangles all cancelled); no edit may leave a contour vertex
// without triangles now, and the validator passes (test below). Then the rounding report
// kept 1 flipped triangle between labels 0 and 3 at (-0.279497, 0.446165,
// 0.701851): 0.018 mm², lying in the three near-coincident planes and oriented against its
// group's exact plane (a face of the label-3 layer ~1e-15 thick between two of the planes,
// which the doubles flatten); each of the ~10 candidate repairs raises the local defect
// count (1 -> 4..41), and the validator's winding rule (2026-12-14) found the output
// inverted (label 1's winding number -1 in front of a 1|0 triangle; 3 inverted pockets
// reported besides the flipped triangle). Valid with no defect since the extended pass's
// trials (rounding.cpp, trial(); docs/core.md, rounding). Reproduce: XSECT_STRESS_DUMP=DIR
// writes DIR/seed_N.json of a failing seed.
TEST(ReconstructStress, Seed122OutputValidatesAndKeepsEveryContourVertex) { validates_with_known_defects(122, 0); }
TEST(ReconstructStress, Seed122RepairKeepsContours) { stress(122, 123, false, true); }

// Formerly "failing" (legacy generator), now refused as input: each scene has two sections
// on exactly the same plane (unit normals identical in double, same origin) whose known
// regions overlap, with different images; the earlier section won on both known regions,
// so the later one's contours were missing from the mesh. validate_sections now names the
// two sections (docs/sections.md, "Sections on one plane").
TEST(ReconstructStress, FormerlyFailingSeedsWithTwoSectionsOnOnePlaneAreRejected) {
  for (unsigned seed : {46u, 60u, 68u, 76u, 100u, 101u, 156u, 160u, 207u, 212u, 228u, 303u}) {
    try {
      (void)random_scene(seed, true);
      ADD_FAILURE() << "seed " << seed << ": accepted";
    } catch (const InputError& e) {
      EXPECT_NE(e.problem.find("lies on the same plane as section 'r"), std::string::npos)
          << "seed " << seed << ": " << e.what();
    }
  }
}

// Two partial sections on one plane, frames reflected ((u, v) and (v, u): opposite normals)
// and origins apart, known regions touching along world x = 0, different images: valid
// input, and both images are interpolated.
TEST(ReconstructScenes, SectionsOnOnePlaneWithDisjointKnownRegionsAreValid) {
  auto a = section("a", {0, 0, 0.5}, {1, 0, 0}, {0, 1, 0});
  a.known = std::vector<Polygon2WithHoles>{{rect(0, -2, 4, 2), {}}};
  a.regions.push_back({1, {rect(1, -1, 3, 1), {}}});
  auto b = section("b", {-1, 0, 0.5}, {0, 1, 0}, {1, 0, 0});  // world x = -1 + t, y = s
  b.known = std::vector<Polygon2WithHoles>{{rect(-2, -3, 2, 1), {}}};
  b.regions.push_back({2, {rect(-1, -2, 1, 0), {}}});
  auto c = section("c", {0, 0, -2}, {1, 0, 0}, {0, 1, 0});  // a parallel full section
  c.regions.push_back({1, {ngon({2, 0}, 1, 6), {}}});
  const SectionSet s = make_set({a, b, c}, Box3{{-5, -5, -5}, {5, 5, 5}});
  const Reconstruction r = reconstruct(s);
  expect_valid(r, s, "one plane");
}

// The same partial section twice on one plane, the second in the reflected frame (world
// x = t, y = s): overlapping known regions with identical images are valid input (e.g.
// repeated frames of an unmoved probe) and reconstruct valid.
TEST(ReconstructScenes, SectionsOnOnePlaneWithTheSameImageWhereTheyOverlapAreValid) {
  auto a = section("a", {0, 0, 0.5}, {1, 0, 0}, {0, 1, 0});
  a.known = std::vector<Polygon2WithHoles>{{rect(0, -2, 4, 2), {}}};
  a.regions.push_back({1, {rect(1, -1, 3, 1), {}}});
  auto b = section("b", {0, 0, 0.5}, {0, 1, 0}, {1, 0, 0});
  b.known = std::vector<Polygon2WithHoles>{{rect(-2, 0, 2, 4), {}}};
  b.regions.push_back({1, {rect(-1, 1, 1, 3), {}}});
  auto c = section("c", {0, 0, -2}, {1, 0, 0}, {0, 1, 0});
  c.regions.push_back({1, {ngon({2, 0}, 1, 6), {}}});
  const SectionSet s = make_set({a, b, c}, Box3{{-5, -5, -5}, {5, 5, 5}});
  const Reconstruction r = reconstruct(s);
  expect_valid(r, s, "one plane, same image");
}

// Formerly failing (found 2026-12-14 by the validator's winding rule; the old validator
// passed it): seed 288 (4 sections, 2 of them background only; 216 triangles) kept an
// inverted pocket after rounding: 4 triangles of label 2 of area 1e-31 to 6e-31 mm^2 near
// (2.1472, -1.9517, 0.7232), interface triangles 3, 4 (2|0) and 153, 158 (0|2), bounded a
// tetrahedron turned inside out (label 2's winding number -1 in front of 3 and 4; confirmed
// by an independent exact count). Nothing intersected and no triangle was degenerate, so
// the rounding repair did not see it; it now repairs such pockets (212 triangles).
TEST(ReconstructStress, Seed288InvertedPocketIsRepaired) { stress(288, 289, false); }

// Formerly failing, found 2026-12-14 (session 8) by running seeds 331-1331 by hand
// (XSECT_STRESS_FROM/TO). Seed 652: "triangles intersect after rounding: between labels 0
// and 1 at (-0.47421, 1.00838, -0.87753) and between labels 1 and 0 at (-0.46111, 1.00835,
// -0.87809)": a wedge of label 1 between two section planes whose normals differ by ~1e-16,
// rounded into two coincident triangles (0 -> 1 -> 0) whose fusion would uncover an input
// contour edge; a trial repairs it (rounding.cpp, trial()). Seed 1036: a triangle flipped
// by the rounding (labels 1|0 at (-0.63310, 1.30870, -0.76629)), four exact points ~1e-16
// apart on four distinct doubles where two pairs of near-coincident planes cross (a cluster
// collapse repairs it: clusters()), and an inverted pocket of label 1 (winding -1): a flat
// pentagon triangulated once on each of two planes 3e-17 apart, all six faces 1 -> 0, closed
// by themselves and inside out; removed after the collapse of a 1-ulp edge (trial() then
// shell()). docs/core.md, rounding.
TEST(ReconstructStress, Seeds652_1036AreValid) {
  for (unsigned s : {652u, 1036u}) stress(s, s + 1, false);
}

// Found 2026-12-14 (session 9) by running seeds 1331-2331 by hand (every other seed valid or
// refused as input); the session-8 core fails them too.
// Seed 2035 (formerly a flipped triangle and three intersecting pairs, labels 0|2 and 1|0
// near (0.424, -1.695, -0.744), which the extended pass removed; then 2 pockets where labels
// 1 and 2 overlapped: label 1's winding number 1 in front of a 0|2 triangle, label 2's 1 in
// front of a 1|0 one, validator "the labels overlap"): a flat tetrahedron of label 0 (three
// 0|2 faces, one 1|0 face; its fourth vertex 5.3e-19 mm on the wrong side of that face's
// plane on the doubles) turned inside out; the winding rule does not count label 0, so its
// inversion shows as 1 and 2 overlapping. The hand-over of the part to label 1 repaired it
// (rounding.cpp, hand_overs()); since collapses may not flip the triangles they move (seed
// 1862, below) no real-length collapse happens here and single edits repair the seed (15
// edge insertions, two collapses of 2.8e-17 mm, 21 flips): the hand-over is not reached
// (its unit test: Rounding.AnInvertedLayerOfTheBackgroundBetweenTwoLabelsIsHandedToOneOfThem).
TEST(ReconstructStress, Seed2035IsValid) { stress(2035, 2036, false); }

// Seed 1862 (formerly 1 flipped triangle after rounding between labels 0 and 2 at
// (0.060187, 1.920488, -2.517951); the validator passed, the report listed the defect): the
// repair's own collapse of a 0.29 mm edge (vertex 63 onto 53) lowered the count by 2 but
// flipped triangle (58, 53, 88), 0.012 mm², against its group's plane (53 is 0.19 mm off
// it), which no edit repaired afterwards. A collapse may no longer leave a triangle it moves
// flipped or degenerate (rounding.cpp, try_edit()); the seed is valid with no defect.
TEST(ReconstructStress, Seed1862LeavesNoDefect) { stress(1862, 1863, false); }

// Found 2026-12-14 (session 9) by running seeds 2331-2831 by hand (every other seed valid or
// refused as input); kept as DISABLED_ until session 10. Both scenes have two sections
// through one origin whose normals differ by ~1e-16 (r0/r2 in 2573, r0/r1 in 2719), whose
// contours cross each other. The session-9 core left 2573 an inverted pocket (label 2
// covered twice) and 2719 a flipped triangle and labels 2 and 3 overlapping: flat
// tetrahedra, inside out on the doubles, whose removal would uncover input contour edges.
// In 2573 the tetrahedron came from the rounding repair itself: the sliver (34, 40, 103) of
// a wall, flipped on the doubles (40 is 2e-17 mm from 34-103), was repaired by the collapse
// of 40 onto 103, 0.215 mm. Where the repair leaves defects it now runs again with edge
// insertions that fail alone tried as trials before any costlier collapse (rounding.cpp,
// round_exact_mesh(), repair_pass()): 2573 then gets no collapse at all, and both seeds are
// valid with no defect. Without that second run both fail (docs/core.md).
TEST(ReconstructStress, Seeds2573_2719AreValid) {
  for (unsigned s : {2573u, 2719u}) stress(s, s + 1, false);
}

// Found 2026-12-14 (session 10) by running seeds 2900-12000 by hand (main at afdaa78 fails
// it too): three sections r0, r1, r2 through one origin with normals ~1e-16 apart, and a
// fourth. Both repair runs left one inverted pocket (label 3's winding number -1 in front
// of a 3|0 triangle at (0.19507, -1.15792, 1.34107)): in each, the insertion of a contour
// vertex into a triangle of the bottom of label 3's ~1.8e-17 mm layer (4e-18 mm from its
// plane) repaired an intersecting pair and turned the layer's end inside out, a closed part
// whose removal would uncover an input contour edge. The third run (rounding.cpp,
// round_exact_mesh(), Repairer::adds_pocket()), where no single edit may add a winding-rule
// violation, refuses that insertion and is valid with no defect (docs/core.md). Without the
// third run the seed fails. Reproduce: XSECT_STRESS_DUMP=DIR writes DIR/seed_9291.json.
TEST(ReconstructStress, Seed9291IsValid) { stress(9291, 9292, false); }

// Found 2026-12-14 (session 10, h/seed9291) by running seeds 12000-20000 by hand, failing
// with every run of the repair: three sections through one origin with normals ~1e-16
// apart, plus a fourth. 12448: one intersecting pair (labels 0|3 and 3|0 near (-0.85615,
// 0.66825, 0.69145)), two triangles on the same corners with swapped labels, a layer of
// label 3 of zero thickness on the doubles whose edge 203-230 carries an input contour edge
// alone, so that their fusion is refused; the upper one made by a face insertion of 3.4e-3
// mm. 14748: one inverted pocket (label 3's winding number 0, not 1, in front of a 0|3
// triangle at (0.43464, -4.11704, -4.00251)): a thin closed part of label 3 facing label 0
// only, turned inside out, whose rims carry input contour edges, so that neither removing
// it nor handing it over is allowed. The fourth run (rounding.cpp, round_exact_mesh()), where
// no edit may make such a pair (Repairer::makes_unfusable_pair()) and an inverted part
// facing one label is reversed (Repairer::reversals()), is valid with no defect on both
// (docs/core.md). Without the fourth run both fail; without the pair rule 12448 fails, without
// the reversal 14748. Reproduce: XSECT_STRESS_DUMP=DIR (the directory must exist) writes
// DIR/seed_N.json.
TEST(ReconstructStress, Seeds12448_14748AreValid) {
  for (unsigned s : {12448u, 14748u}) stress(s, s + 1, false);
}

TEST(ReconstructStress, RandomScenesOfPartialAndFullSectionsAreValid) { stress(1, 31); }
// XSECT_STRESS_FROM / XSECT_STRESS_TO (with XSECT_SLOW=1) run another range of seeds by hand.
TEST(ReconstructStress, SLOW_HundredsOfRandomScenesAreValid) {
  if (!slow_enabled()) GTEST_SKIP() << "set XSECT_SLOW=1 (ctest -L slow)";
  const char* from = std::getenv("XSECT_STRESS_FROM");
  const char* to = std::getenv("XSECT_STRESS_TO");
  stress(from ? unsigned(std::stoul(from)) : 31u, to ? unsigned(std::stoul(to)) : 331u);
}

// ---------- shared data ----------

/// Reads, validates and reconstructs the sections file `path` (named `rel` in the output) and
/// checks the result (expect_valid).
void reconstruct_file(const std::string& path, const std::string& rel) {
  sections::ReadNotes notes;
  SectionSet s = sections::read_sections_any(path, &notes);
  sections::validate_sections(s, path, &notes);
  ReconstructOptions opt;
  opt.threads = 2;
  const auto t0 = std::chrono::steady_clock::now();
  const Reconstruction r = reconstruct(s, opt);
  std::cout << "[" << rel << "] " << r.stats.sections << " sections, " << r.stats.input_vertices
            << " vertices, " << r.stats.label_cells << " label cells, " << r.stats.output_triangles
            << " triangles, "
            << std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() << " s\n";
  expect_valid(r, s, rel);
}

/// A file of ../shared/data (XSECT_SHARED_DATA); skipped, saying so, when it is absent.
void shared_file(const std::string& rel) {
  const std::string path = std::string(XSECT_SHARED_DATA) + "/" + rel;
  if (!std::filesystem::exists(path)) GTEST_SKIP() << path << " absent";
  reconstruct_file(path, rel);
}

/// A file copied into testdata/ (testdata/README.md names its source): runs in every clone.
void testdata_file(const std::string& rel) {
  const std::string path = std::string(XSECT_TESTDATA) + "/" + rel;
  ASSERT_TRUE(std::filesystem::exists(path)) << path << " missing from the checkout";
  reconstruct_file(path, rel);
}

TEST(ReconstructData, HeartSimplifiedCslIsValid) { testdata_file("sections/Heart-simplified.csl"); }
// Formerly 3 self-intersections after rounding (near-coincident features on the doubles).
TEST(ReconstructData, SideBishopCslIsValid) { testdata_file("sections/SideBishop.csl"); }
// The largest shared contour file (42 planes in 4 orientations, 9 labels, 32,682 vertices,
// 484 holes; ~11 s, ~1 GB on 2 threads), copied into testdata so that CI runs it whether or
// not ../shared/data is beside the checkout (issue 3: "must run in CI").
TEST(ReconstructData, SLOW_AbdomenCslIsValid) {
  if (!slow_enabled()) GTEST_SKIP() << "set XSECT_SLOW=1 (ctest -L slow)";
  testdata_file("sections/Abdomen.csl");
}

TEST(ReconstructData, SLOW_AllCslAndContourFilesAreValid) {
  if (!slow_enabled()) GTEST_SKIP() << "set XSECT_SLOW=1 (ctest -L slow)";
  int present = 0;
  for (const char* dir : {"contours_csl", "contours_ctr"})
    present += std::filesystem::exists(std::filesystem::path(XSECT_SHARED_DATA) / dir) ? 1 : 0;
  // Not a silent pass: without the shared data nothing here is checked.
  if (present == 0) GTEST_SKIP() << XSECT_SHARED_DATA << " has no contours_csl or contours_ctr (cmake -DXSECT_SHARED_DATA=DIR)";
  for (const char* dir : {"contours_csl", "contours_ctr"}) {
    const std::filesystem::path d = std::filesystem::path(XSECT_SHARED_DATA) / dir;
    if (!std::filesystem::exists(d)) continue;
    std::vector<std::string> files;
    for (const auto& e : std::filesystem::directory_iterator(d)) {
      const auto ext = e.path().extension().string();
      if (ext == ".csl" || ext == ".contour") files.push_back(std::string(dir) + "/" + e.path().filename().string());
    }
    std::sort(files.begin(), files.end());
    for (const auto& f : files) {
      SCOPED_TRACE(f);
      shared_file(f);
    }
  }
}

}  // namespace
}  // namespace xsect::core
