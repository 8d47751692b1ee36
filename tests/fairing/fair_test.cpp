// xsect::fairing (public header xsect/fairing/fair.h) and `xsect fair`: hand-built valid
// multi-label interface meshes from labelled voxel blocks (staircases, stacked boxes),
// checked by eval::validate_interface_mesh, exact constraints and measured roughness.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <map>
#include <nlohmann/json.hpp>

#include "common/point_in_surface.h"
#include "common/run_cli.h"
#include "xsect/common/errors.h"
#include "xsect/eval/validate_output.h"
#include "xsect/fairing/fair.h"
#include "xsect/io/mesh_io.h"
#include "xsect/meshing/label_stats.h"
#include "xsect/sections/io.h"
#include "xsect/sections/validate.h"

namespace xsect::fairing {
namespace {

using meshing::InterfaceMesh;
using sections::Label;

/// Interface mesh of a labelled voxel block: voxel (i, j, k) is the unit cube at
/// (i, j, k) * size with label f(i, j, k); outside the block is label 0. Every face between
/// two different labels becomes two triangles on shared lattice vertices, oriented from the
/// voxel on the negative side (back) to the positive side (front).
InterfaceMesh voxel_mesh(int nx, int ny, int nz, const std::function<Label(int, int, int)>& f,
                         double size = 1.0) {
  InterfaceMesh m;
  std::map<std::array<int, 3>, std::int32_t> ids;
  auto vid = [&](int i, int j, int k) {
    auto [it, fresh] = ids.try_emplace({i, j, k}, static_cast<std::int32_t>(m.vertices.size()));
    if (fresh) m.vertices.push_back({i * size, j * size, k * size});
    return it->second;
  };
  auto lab = [&](int i, int j, int k) -> Label {
    if (i < 0 || j < 0 || k < 0 || i >= nx || j >= ny || k >= nz) return 0;
    return f(i, j, k);
  };
  auto quad = [&](std::array<std::array<int, 3>, 4> c, Label back, Label front) {
    // c is counter-clockwise seen from the front side
    const std::int32_t a = vid(c[0][0], c[0][1], c[0][2]), b = vid(c[1][0], c[1][1], c[1][2]),
                       cc = vid(c[2][0], c[2][1], c[2][2]), d = vid(c[3][0], c[3][1], c[3][2]);
    for (meshing::Tri t : {meshing::Tri{a, b, cc}, meshing::Tri{a, cc, d}}) {
      m.triangles.push_back(t);
      m.label_back.push_back(back);
      m.label_front.push_back(front);
    }
  };
  for (int i = -1; i < nx; ++i)
    for (int j = -1; j < ny; ++j)
      for (int k = -1; k < nz; ++k) {
        const Label l = lab(i, j, k);
        if (j >= 0 && k >= 0 && lab(i + 1, j, k) != l)  // face x = i + 1
          quad({{{i + 1, j, k}, {i + 1, j + 1, k}, {i + 1, j + 1, k + 1}, {i + 1, j, k + 1}}}, l,
               lab(i + 1, j, k));
        if (i >= 0 && k >= 0 && lab(i, j + 1, k) != l)  // face y = j + 1
          quad({{{i, j + 1, k}, {i, j + 1, k + 1}, {i + 1, j + 1, k + 1}, {i + 1, j + 1, k}}}, l,
               lab(i, j + 1, k));
        if (i >= 0 && j >= 0 && lab(i, j, k + 1) != l)  // face z = k + 1
          quad({{{i, j, k + 1}, {i + 1, j, k + 1}, {i + 1, j + 1, k + 1}, {i, j + 1, k + 1}}}, l,
               lab(i, j, k + 1));
      }
  return m;
}

/// A stepped ramp: label 1 where k < 1 + i / 2 (a staircase of 2-voxel treads).
InterfaceMesh staircase() {
  return voxel_mesh(10, 4, 7, [](int i, int, int k) { return Label(k < 1 + i / 2 ? 1 : 0); });
}

/// Two stacked 4x4x3 boxes, label 1 below label 2, inside label 0.
InterfaceMesh stacked_boxes() {
  return voxel_mesh(4, 4, 6, [](int, int, int k) { return Label(k < 3 ? 1 : 2); });
}

sections::SectionSet no_sections(Box3 box) {
  sections::SectionSet s;
  s.labels = {{1, "one", {1, 0, 0}}, {2, "two", {0, 1, 0}}};
  s.box = box;
  return s;
}

double volume(const InterfaceMesh& m, Label l) {
  return meshing::label_stats(meshing::extract_label_surface(m, l)).volume_mm3;
}

void expect_valid(const InterfaceMesh& m, const sections::SectionSet* s) {
  const eval::ValidationResult v = eval::validate_interface_mesh(m, s);
  for (const auto& i : v.issues) ADD_FAILURE() << i.check << ": " << i.where << ": " << i.message;
}

TEST(FairInterfaceMesh, HandBuiltMeshesAreValidBeforeFairing) {
  expect_valid(staircase(), nullptr);
  expect_valid(stacked_boxes(), nullptr);
}

TEST(FairInterfaceMesh, NoneIsTheIdentity) {
  const InterfaceMesh m = staircase();
  FairOptions o;
  o.level = FairLevel::none;
  const FairingResult r = fair_interface_mesh(m, no_sections({{-2, -2, -2}, {12, 6, 9}}), o);
  EXPECT_EQ(r.mesh.vertices, m.vertices);
  EXPECT_EQ(r.mesh.triangles, m.triangles);
  EXPECT_EQ(r.mesh.label_front, m.label_front);
  EXPECT_EQ(r.mesh.label_back, m.label_back);
  EXPECT_EQ(r.stats.max_move_mm, 0.0);
}

/// A closed octahedron of `label_in` (radius r, centre c) inside label `label_out`: its
/// triangles' normals point out of it, from label_in (back) into label_out (front).
void add_bubble(InterfaceMesh& m, const Point3& c, double r, Label label_in, Label label_out) {
  const auto b = static_cast<std::int32_t>(m.vertices.size());
  for (const Point3& d : {Point3{r, 0, 0}, Point3{-r, 0, 0}, Point3{0, r, 0}, Point3{0, -r, 0}, Point3{0, 0, r},
                          Point3{0, 0, -r}})
    m.vertices.push_back(c + d);
  // +x = 0, -x = 1, +y = 2, -y = 3, +z = 4, -z = 5; counter-clockwise seen from outside.
  const int f[8][3] = {{0, 2, 4}, {2, 1, 4}, {1, 3, 4}, {3, 0, 4}, {2, 0, 5}, {1, 2, 5}, {3, 1, 5}, {0, 3, 5}};
  for (const auto& t : f) {
    m.triangles.push_back({b + t[0], b + t[1], b + t[2]});
    m.label_back.push_back(label_in);
    m.label_front.push_back(label_out);
  }
}

// The nesting guard (docs/fairing.md "Guard"): a tiny closed label-0 bubble (an octahedron of
// radius 0.01 mm) inside label 1 (a 4 mm voxel cube), 0.07 mm deep behind the cube's corner.
// The first smoothing step moves the corner far past it (fairing the cube alone puts the
// bubble's centre outside label 1): no triangle would cross another at the end of the step,
// only the bubble would end outside the surface that enclosed it (the validator: "negative
// volume ... not a cavity inside another component"). The guard must see it, damp or undo
// the steps that pass it, and return a valid mesh with the bubble still inside label 1.
TEST(FairInterfaceMesh, NestingGuardKeepsATinyBubbleInsideTheLabelAroundIt) {
  const InterfaceMesh cube = voxel_mesh(4, 4, 4, [](int, int, int) { return Label(1); });
  const Point3 c{0.04, 0.04, 0.04};
  InterfaceMesh m = cube;
  add_bubble(m, c, 0.01, 0, 1);
  expect_valid(m, nullptr);
  const sections::SectionSet s = no_sections({{-2, -2, -2}, {6, 6, 6}});
  // Without the bubble, light fairing moves the corner past where the bubble is.
  const FairingResult alone = fair_interface_mesh(cube, s);
  ASSERT_FALSE(test::is_inside(meshing::extract_label_surface(alone.mesh, 1), c));
  EXPECT_EQ(alone.stats.nesting_blamed, 0u);
  for (bool remesh : {true, false}) {
    FairOptions o;
    o.remesh = remesh;
    const FairingResult r = fair_interface_mesh(m, s, o);
    expect_valid(r.mesh, nullptr);
    EXPECT_GT(r.stats.nesting_blamed, 0u);
    EXPECT_GT(r.stats.max_move_mm, 0.1);  // the rest of the cube is still smoothed
    // The bubble's centre (its vertices stay within the corner's undone steps) is inside
    // label 1's outer surface, not counting the bubble's own triangles.
    InterfaceMesh without = r.mesh;  // the faired mesh without the bubble's triangles
    without.triangles.clear(), without.label_back.clear(), without.label_front.clear();
    for (std::size_t t = 0; t < r.mesh.triangles.size(); ++t)
      if (r.mesh.triangles[t][0] < static_cast<std::int32_t>(cube.vertices.size())) {
        without.triangles.push_back(r.mesh.triangles[t]);
        without.label_back.push_back(r.mesh.label_back[t]);
        without.label_front.push_back(r.mesh.label_front[t]);
      }
    ASSERT_EQ(without.triangles.size() + 8, r.mesh.triangles.size());
    const meshing::LabelSurface outer = meshing::extract_label_surface(without, 1);
    Point3 centre{0, 0, 0};
    for (std::size_t i = cube.vertices.size(); i < r.mesh.vertices.size(); ++i)
      centre = centre + (1.0 / 6) * r.mesh.vertices[i];
    EXPECT_TRUE(test::is_inside(outer, centre)) << "remesh " << remesh;
    EXPECT_LT(volume(r.mesh, 1), volume(cube, 1));
  }
}

// The last check behind the step guards (winding_rule_fallback): a faired mesh that breaks
// the validator's winding rule is replaced by the input; a valid one is kept as it is.
TEST(FairInterfaceMesh, WindingRuleFallbackReturnsTheInputWhenAPieceEndsOnTheWrongSide) {
  const InterfaceMesh cube = voxel_mesh(4, 4, 4, [](int, int, int) { return Label(1); });
  InterfaceMesh island = cube;  // a label-2 island inside label 1: valid
  add_bubble(island, {2, 2, 2}, 0.5, 2, 1);
  expect_valid(island, nullptr);
  InterfaceMesh kept = island;
  EXPECT_EQ(winding_rule_fallback(cube, kept), 0u);
  EXPECT_EQ(kept.triangles, island.triangles);
  EXPECT_EQ(kept.vertices.size(), island.vertices.size());
  // The same island carried outside label 1 (no triangle crosses another): its triangles
  // still say label 1 is around it, where label 1's surface does not wind.
  InterfaceMesh outside = cube;
  add_bubble(outside, {6, 2, 2}, 0.5, 2, 1);
  const std::size_t bad = winding_rule_fallback(island, outside);
  EXPECT_GT(bad, 0u);
  EXPECT_EQ(outside.triangles, island.triangles);  // the input is returned
  EXPECT_EQ(outside.vertices.size(), island.vertices.size());
  // fair_interface_mesh records the check: nothing to fall back from on a valid result.
  const FairingResult r = fair_interface_mesh(island, no_sections({{-2, -2, -2}, {6, 6, 6}}));
  expect_valid(r.mesh, nullptr);
  EXPECT_FALSE(r.stats.fell_back);
  EXPECT_EQ(r.stats.winding_violations, 0u);
}

TEST(FairInterfaceMesh, LightSmoothsAStaircaseKeepingValidityAndVolume) {
  const InterfaceMesh m = staircase();
  const sections::SectionSet s = no_sections({{-2, -2, -2}, {12, 6, 9}});
  const FairingResult r = fair_interface_mesh(m, s);
  expect_valid(r.mesh, nullptr);
  EXPECT_GT(r.stats.max_move_mm, 0.05);
  EXPECT_LT(r.stats.roughness_after, 0.5 * r.stats.roughness_before)
      << r.stats.roughness_before << " -> " << r.stats.roughness_after;
  EXPECT_DOUBLE_EQ(r.stats.roughness_before, roughness(m));
  const double v0 = volume(m, 1), v1 = volume(r.mesh, 1);
  EXPECT_NEAR(v1 / v0, 1.0, 0.05) << v0 << " -> " << v1;
}

TEST(FairInterfaceMesh, JunctionCurveStaysSharedAndPlanarWhileItsCornersRound) {
  const InterfaceMesh m = stacked_boxes();
  const sections::SectionSet s = no_sections({{-2, -2, -2}, {6, 6, 8}});
  const std::vector<VertexConstraint> c = classify_vertices(m, s);
  std::size_t rim = 0;
  for (std::size_t i = 0; i < m.vertices.size(); ++i) {
    const bool on_rim = m.vertices[i].z == 3 &&
                        (m.vertices[i].x == 0 || m.vertices[i].x == 4 || m.vertices[i].y == 0 ||
                         m.vertices[i].y == 4);
    EXPECT_EQ(c[i].on_curve, on_rim) << i;
    rim += on_rim;
  }
  EXPECT_EQ(rim, 16u);
  FairOptions no_remesh;
  no_remesh.remesh = false;
  const FairingResult r = fair_interface_mesh(m, s, no_remesh);
  expect_valid(r.mesh, nullptr);
  EXPECT_EQ(r.mesh.triangles, m.triangles);  // light without remeshing: connectivity unchanged
  bool rim_moved = false;
  for (std::size_t i = 0; i < m.vertices.size(); ++i)
    if (c[i].on_curve) {
      EXPECT_EQ(r.mesh.vertices[i].z, 3.0) << "the 1D Laplacian keeps the planar curve planar";
      rim_moved = rim_moved || r.mesh.vertices[i] != m.vertices[i];
    }
  EXPECT_TRUE(rim_moved);
  // the one shared interface moved once for both labels: both surfaces use the same vertices
  const auto s1 = meshing::extract_label_surface(r.mesh, 1), s2 = meshing::extract_label_surface(r.mesh, 2);
  std::size_t shared = 0;
  for (const auto& p : s1.vertices) shared += std::count(s2.vertices.begin(), s2.vertices.end(), p);
  EXPECT_EQ(shared, 25u);  // the 5x5 lattice of the 1|2 interface
  EXPECT_NEAR(volume(r.mesh, 1) / volume(m, 1), 1.0, 0.08);
  EXPECT_NEAR(volume(r.mesh, 2) / volume(m, 2), 1.0, 0.08);
}

/// The section z = 2 through label 1 of a 4 x 4 block on [0, 4]^2 (known on [-1, 5]^2).
sections::Section section_z2_through_block() {
  sections::Section q;
  q.id = "z2";
  q.origin = {0, 0, 2};
  q.known = std::vector<Polygon2WithHoles>{{{{-1, -1}, {5, -1}, {5, 5}, {-1, 5}}, {}}};
  q.regions.push_back({1, {{{0, 0}, {4, 0}, {4, 4}, {0, 4}}, {}}});
  return q;
}

/// Stacked boxes with a section z = 2 through label 1 (known on [-1, 5]^2) and a section
/// z = 4 known only beside the blocks (x in [4.5, 5.5]: all label 0 there).
sections::SectionSet sections_through_boxes() {
  sections::SectionSet s = no_sections({{-2, -2, -2}, {6, 6, 8}});
  s.sections.push_back(section_z2_through_block());
  sections::Section b;
  b.id = "z4_beside";
  b.origin = {0, 0, 4};
  b.known = std::vector<Polygon2WithHoles>{{{{4.5, -1}, {5.5, -1}, {5.5, 5}, {4.5, 5}}, {}}};
  s.sections.push_back(b);
  sections::validate_sections(s, "test");
  return s;
}

TEST(FairInterfaceMesh, VerticesOnKnownRegionsStayBitIdenticalAndContoursAreInterpolated) {
  const InterfaceMesh m = stacked_boxes();
  const sections::SectionSet s = sections_through_boxes();
  expect_valid(m, &s);
  const std::vector<VertexConstraint> c = classify_vertices(m, s);
  std::size_t fixed = 0;
  for (std::size_t i = 0; i < m.vertices.size(); ++i) {
    EXPECT_EQ(c[i].on_section, m.vertices[i].z == 2) << i;
    fixed += c[i].on_section;
  }
  EXPECT_EQ(fixed, 16u);  // the contour square's lattice vertices
  // Every free vertex here is a cap (its interfaces are seen by one section at most), and
  // open caps stay by default (cap_move_fraction 0): let them move to test the constraints.
  FairOptions o;
  o.cap_move_fraction = 0.1;
  const FairingResult r = fair_interface_mesh(m, s, o);
  expect_valid(r.mesh, &s);
  EXPECT_EQ(r.stats.fixed_on_section, 16u);
  bool moved_in_z4 = false;
  for (std::size_t i = 0; i < m.vertices.size(); ++i) {
    const Point3 &a = m.vertices[i], &b = r.mesh.vertices[i];
    if (c[i].on_section) {
      EXPECT_EQ(b, a) << i;
    }
    // every vertex keeps its side of every section plane; on the z = 4 plane outside its
    // known region vertices are free but stay in the plane
    if (a.z < 2) {
      EXPECT_LT(b.z, 2.0) << i;
    }
    if (a.z > 2 && a.z < 4) {
      EXPECT_TRUE(b.z > 2 && b.z < 4) << i;
    }
    if (a.z == 4) {
      EXPECT_EQ(b.z, 4.0) << i;
      moved_in_z4 = moved_in_z4 || b != a;
    }
    if (a.z > 4) {
      EXPECT_GT(b.z, 4.0) << i;
    }
  }
  EXPECT_TRUE(moved_in_z4);
  EXPECT_GT(r.stats.max_move_mm, 0.05);
}

// The core's double vertices are not always within 1 ulp of their section plane (oblique
// phantom: 1.06 ulp-boxes off), yet the validator holds them to the contour (it matches
// within 1e-9 of the diagonal, docs/output.md). Such a vertex must be fixed too; one
// clearly off the plane must not.
TEST(FairInterfaceMesh, VertexAFewUlpsOffAKnownRegionIsFixedLikeTheValidatorSeesIt) {
  InterfaceMesh m = stacked_boxes();
  const sections::SectionSet s = sections_through_boxes();
  std::size_t nudged = m.vertices.size();
  for (std::size_t i = 0; i < m.vertices.size() && nudged == m.vertices.size(); ++i)
    if (m.vertices[i].z == 2) nudged = i;
  ASSERT_LT(nudged, m.vertices.size());
  for (int k = 0; k < 4; ++k)  // 4 ulps above the plane
    m.vertices[nudged].z = std::nextafter(m.vertices[nudged].z, 3.0);
  std::vector<VertexConstraint> c = classify_vertices(m, s);
  EXPECT_TRUE(c[nudged].on_section);
  m.vertices[nudged].z = 2 + 1e-3;  // far beyond 1e-9 of the diagonal
  c = classify_vertices(m, s);
  EXPECT_FALSE(c[nudged].on_section);
}

TEST(FairInterfaceMesh, BoxFaceVerticesMoveWithinTheFacePlane) {
  const InterfaceMesh m = staircase();
  // The staircase stands on the box floor and touches its x = 0, y = 0 and y = 4 faces:
  // its stepped side profiles lie on the box and are smoothed within those planes.
  const sections::SectionSet s = no_sections({{0, 0, 0}, {12, 4, 9}});
  const FairingResult r = fair_interface_mesh(m, s);
  expect_valid(r.mesh, nullptr);
  EXPECT_GT(r.stats.box_face_vertices, 0u);
  bool moved_on_face = false;
  for (std::size_t i = 0; i < m.vertices.size(); ++i) {
    const Point3 &a = m.vertices[i], &b = r.mesh.vertices[i];
    if (a.x == 0) {
      EXPECT_EQ(b.x, 0.0) << i;
    }
    if (a.y == 0 || a.y == 4) {
      EXPECT_EQ(a.y, b.y) << i;
      moved_on_face = moved_on_face || b != a;
    }
    if (a.z == 0) {
      EXPECT_EQ(b.z, 0.0) << i;
    }
  }
  EXPECT_TRUE(moved_on_face);
  EXPECT_LT(r.stats.roughness_after, r.stats.roughness_before);
}

TEST(FairInterfaceMesh, SplitLongEdgesSplitsAndStaysValid) {
  const InterfaceMesh m = staircase();
  const sections::SectionSet s = no_sections({{-2, -2, -2}, {12, 6, 9}});
  FairOptions o;
  o.split_long_edges = true;
  const FairingResult r = fair_interface_mesh(m, s, o);
  EXPECT_GT(r.stats.edges_split, 0u);
  EXPECT_EQ(r.mesh.vertices.size(), m.vertices.size() + r.stats.edges_split);
  expect_valid(r.mesh, nullptr);
  EXPECT_NEAR(volume(r.mesh, 1) / volume(m, 1), 1.0, 0.05);
}

TEST(FairInterfaceMesh, GuardHalvesOrUndoesStepsThatWouldBreakValidity) {
  // Aggressive factors on thin slabs of two labels separated by a one-voxel gap, and on a
  // staircase pressed against the box: unguarded, steps would fold triangles flat or
  // through each other; the guard halves or undoes them and every state stays valid.
  const InterfaceMesh gap = voxel_mesh(6, 3, 3, [](int i, int, int k) {
    return Label(k == 1 && i > 0 && i < 5 ? 0 : (k == 0 ? 1 : 2));
  });
  expect_valid(gap, nullptr);
  FairOptions o;
  o.iterations = 30;
  o.lambda = 0.9;
  o.mu = -0.95;
  const FairingResult r1 = fair_interface_mesh(gap, no_sections({{-2, -2, -2}, {8, 5, 5}}), o);
  expect_valid(r1.mesh, nullptr);
  const FairingResult r2 = fair_interface_mesh(staircase(), no_sections({{0, 0, 0}, {12, 4, 9}}), o);
  expect_valid(r2.mesh, nullptr);
  EXPECT_GT(r1.stats.steps_halved + r1.stats.steps_undone + r2.stats.steps_halved +
                r2.stats.steps_undone,
            0u);
}

// Umbrella steps shrink a thin part by its curvature (mean-curvature flow), whatever the
// data say: on the frog from 6 frames light lost a third of the volume of the blood vessels
// and the skeleton (docs/fairing.md, "Volume keeping"). keep_volume must hold every label's
// volume where plain light measurably shrinks it, and stay valid.
TEST(FairInterfaceMesh, KeepVolumeHoldsTheVolumeOfAThinRodThatLightShrinks) {
  // A 2 x 2 x 8 rod of label 1 standing on a 6 x 6 slab of label 2, in label 0.
  const InterfaceMesh m = voxel_mesh(6, 6, 9, [](int i, int j, int k) {
    if (k == 0) return Label(2);
    return Label(i >= 2 && i < 4 && j >= 2 && j < 4 ? 1 : 0);
  });
  expect_valid(m, nullptr);
  const sections::SectionSet s = no_sections({{-2, -2, -2}, {8, 8, 11}});
  FairOptions no_volume;
  no_volume.keep_volume = false;
  const FairingResult plain = fair_interface_mesh(m, s, no_volume);
  expect_valid(plain.mesh, nullptr);
  const double v1 = volume(m, 1), v2 = volume(m, 2);
  const double shrink = volume(plain.mesh, 1) / v1 - 1;
  EXPECT_LT(shrink, -0.03) << "light without volume keeping should shrink the thin rod";
  EXPECT_FALSE(plain.stats.keep_volume);

  const FairingResult kept = fair_interface_mesh(m, s);  // the default keeps volumes
  expect_valid(kept.mesh, nullptr);
  EXPECT_TRUE(kept.stats.keep_volume);
  EXPECT_NEAR(volume(kept.mesh, 1) / v1, 1.0, 0.005) << "light changed it by " << shrink;
  EXPECT_NEAR(volume(kept.mesh, 2) / v2, 1.0, 0.005);
  EXPECT_LT(kept.stats.max_volume_change, 0.005);
  EXPECT_LT(kept.stats.roughness_after, kept.stats.roughness_before);
  std::printf("[ measured ] thin rod, label 1 volume: light %+.2f%%, keep_volume %+.3f%% (label 2 %+.3f%%)\n",
              100 * shrink, 100 * (volume(kept.mesh, 1) / v1 - 1), 100 * (volume(kept.mesh, 2) / v2 - 1));
}

// Closed caps (FairOptions::closed_cap_fraction, docs/fairing.md): a 4 x 4 x 4 block of
// label 1 cut by a section at z = 2; its flat top (z = 4) is a cap. With a second section
// at z = 6 whose known region shows no label 1 above the block, the cap is closed off by
// data and may round by up to closed_cap_fraction x its distance to the known regions; with
// no such section (open cap, toward the box) closed_cap_fraction changes nothing.
TEST(FairInterfaceMesh, ClosedCapRoundsOnlyWhereASectionBeyondShowsTheLabelEnds) {
  const InterfaceMesh m = voxel_mesh(4, 4, 4, [](int, int, int) { return Label(1); });
  auto stack = [](bool with_empty_section) {
    sections::SectionSet s = no_sections({{-2, -2, -2}, {6, 6, 8}});
    s.sections.push_back(section_z2_through_block());
    if (with_empty_section) {
      sections::Section e;
      e.id = "z6_empty";
      e.origin = {0, 0, 6};
      e.known = std::vector<Polygon2WithHoles>{{{{-1, -1}, {5, -1}, {5, 5}, {-1, 5}}, {}}};
      s.sections.push_back(e);
    }
    sections::validate_sections(s, "test");
    return s;
  };
  auto top_move = [&](const FairingResult& r) {
    double mx = 0;
    for (std::size_t i = 0; i < m.vertices.size(); ++i)
      if (m.vertices[i].z == 4) mx = std::max(mx, norm(r.mesh.vertices[i] - m.vertices[i]));
    return mx;
  };
  FairOptions closed;
  closed.closed_cap_fraction = 1;
  const sections::SectionSet open_s = stack(false), closed_s = stack(true);
  const FairingResult open_default = fair_interface_mesh(m, open_s);
  const FairingResult open_closed = fair_interface_mesh(m, open_s, closed);
  EXPECT_EQ(open_closed.mesh.vertices, open_default.mesh.vertices) << "an open cap is not closed";
  const FairingResult shut_default = fair_interface_mesh(m, closed_s);
  const FairingResult shut_closed = fair_interface_mesh(m, closed_s, closed);
  expect_valid(shut_closed.mesh, &closed_s);
  // the top is 2 mm from both sections: open caps do not move by default
  // (cap_move_fraction 0), closed ones up to 2 mm
  EXPECT_EQ(top_move(shut_default), 0.0);
  EXPECT_GT(top_move(shut_closed), 0.25);
  EXPECT_LE(top_move(shut_closed), 2.0 + 1e-12);
  for (std::size_t i = 0; i < m.vertices.size(); ++i)
    if (m.vertices[i].z == 2) {
      EXPECT_EQ(shut_closed.mesh.vertices[i], m.vertices[i]) << i;  // the contour stays
    }
  std::printf("[ measured ] cap top move: default %.3f mm, closed caps %.3f mm\n", top_move(shut_default),
              top_move(shut_closed));
}

// Target surface (FairOptions::target_sigma, docs/fairing.md "Target surface"): the
// staircase's label indicators smoothed by a Gaussian have their zero near the ramp
// z = (x + 1) / 2 through the treads' middles and the risers' halves. The target steps must
// bring the top surface nearer that ramp than the exact staircase and than light alone,
// keep every box-face coordinate bit-identical, and stay valid.
TEST(FairInterfaceMesh, TargetSurfacePullsAStaircaseOntoItsSmoothedRampKeepingTheBox) {
  const InterfaceMesh m = staircase();
  const sections::SectionSet s = no_sections({{0, 0, 0}, {12, 4, 9}});
  // sigma small against the steps (treads 2, risers 1): the smoothed zero of a part as thin
  // as sigma shrinks toward its inside (measured: sigma 0.5 / 1.5 / 2 / 3 -> RMS 0.10 / 0.49
  // / 0.49 / 0.93; light 0.12, exact 0.39), the scale limit docs/fairing.md states.
  FairOptions t;
  t.target_sigma = 0.5;
  const FairingResult light = fair_interface_mesh(m, s);
  const FairingResult target = fair_interface_mesh(m, s, t);
  // RMS distance (along z) of the top surface's inner vertices (not on the box's y faces,
  // away from the ramp's two ends) to the ramp.
  auto rms = [&](const InterfaceMesh& r) {
    double sum = 0;
    int n = 0;
    for (std::size_t i = 0; i < m.vertices.size(); ++i) {
      const Point3& a = m.vertices[i];
      if (a.y <= 0 || a.y >= 4 || a.x < 1 || a.x > 9 || a.z < 1) continue;
      const double dz = r.vertices[i].z - (r.vertices[i].x + 1) / 2;
      sum += dz * dz;
      ++n;
    }
    return std::sqrt(sum / n);
  };
  const double e0 = rms(m), e_light = rms(light.mesh), e_target = rms(target.mesh);
  EXPECT_LT(e_target, e_light);
  EXPECT_LT(e_target, 0.5 * e0);
  for (std::size_t i = 0; i < m.vertices.size(); ++i) {
    const Point3 &a = m.vertices[i], &b = target.mesh.vertices[i];
    if (a.x == 0) {
      EXPECT_EQ(b.x, 0.0) << i;
    }
    if (a.y == 0 || a.y == 4) {
      EXPECT_EQ(a.y, b.y) << i;
    }
    if (a.z == 0) {
      EXPECT_EQ(b.z, 0.0) << i;
    }
  }
  std::printf("[ measured ] staircase, RMS distance to the ramp: exact %.3f, light %.3f, target %.3f\n", e0,
              e_light, e_target);
  // A grid too fine for 32-bit voxel indices is bad input naming the option, not a crash.
  t.target_spacing = 1e-4;
  try {
    fair_interface_mesh(m, s, t);
    ADD_FAILURE() << "no error for a 1e-4 mm target grid";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("--fair-target-spacing"), std::string::npos) << e.what();
  }
}

// FairOptions::target_thin: a one-voxel slab of label 2 inside label 1 is thinner than
// 1.5 sigma (sigma 2): its smoothed indicator one sigma inside stays below 0.3, so its
// vertices are held in every step, while light alone rounds its rim.
TEST(FairInterfaceMesh, TargetThinHoldsTheVerticesOfAThinSlab) {
  const InterfaceMesh m = voxel_mesh(8, 8, 7, [](int i, int j, int k) {
    return Label(k == 3 && i >= 2 && i < 6 && j >= 2 && j < 6 ? 2 : 1);
  });
  expect_valid(m, nullptr);
  const sections::SectionSet s = no_sections({{-2, -2, -2}, {10, 10, 9}});
  FairOptions o;
  o.target_sigma = 2;
  const FairingResult moved = fair_interface_mesh(m, s, o);
  o.target_thin = 0.3;
  const FairingResult held = fair_interface_mesh(m, s, o);
  expect_valid(moved.mesh, nullptr);
  expect_valid(held.mesh, nullptr);
  EXPECT_GT(held.stats.thin_vertices, 0u);
  EXPECT_EQ(moved.stats.thin_vertices, 0u);
  bool slab_moved = false;
  for (std::size_t t = 0; t < m.triangles.size(); ++t) {
    if (m.label_front[t] != 2 && m.label_back[t] != 2) continue;
    for (std::int32_t v : m.triangles[t]) {
      slab_moved = slab_moved || moved.mesh.vertices[v] != m.vertices[v];
      // held: only the slab's rim corners (junction corners, fixed anyway) or held vertices
      EXPECT_EQ(held.mesh.vertices[v], m.vertices[v]) << v;
    }
  }
  EXPECT_TRUE(slab_moved);
}

/// The index of the vertex of `m` at p (exact compare), or -1.
std::int32_t vertex_at(const InterfaceMesh& m, const Point3& p) {
  for (std::size_t i = 0; i < m.vertices.size(); ++i)
    if (m.vertices[i] == p) return static_cast<std::int32_t>(i);
  return -1;
}

bool has_edge(const InterfaceMesh& m, std::int32_t a, std::int32_t b) {
  for (const auto& t : m.triangles)
    for (int k = 0; k < 3; ++k)
      if ((t[k] == a && t[(k + 1) % 3] == b) || (t[k] == b && t[(k + 1) % 3] == a)) return true;
  return false;
}

// Remeshing (FairOptions::remesh, docs/fairing.md "Remeshing"). The stacked boxes with the
// section z = 2 through label 1: every free vertex is an open cap (its interfaces are seen
// by one section at most), which smoothing leaves where it is by default, so what changes
// the triangles here is the remeshing alone. A top-face vertex of label 2 moved within its
// plane makes slivers; remeshing must raise the minimum angle, stay valid and keep the
// known-region vertices bit-identical; without it the sliver stays.
TEST(FairInterfaceMesh, RemeshingRaisesTheMinimumAngleOfAKnownSliverKeepingFixedVertices) {
  InterfaceMesh m = stacked_boxes();
  const sections::SectionSet s = sections_through_boxes();
  const std::int32_t v = vertex_at(m, {1, 1, 6});
  ASSERT_GE(v, 0);
  m.vertices[v] = {1.8, 1.0, 6};  // inside its star's convex hexagon: valid, but slivers
  expect_valid(m, &s);
  const double before = min_angle_stats(m).min_deg;
  ASSERT_LT(before, 8.0);
  const std::vector<VertexConstraint> c = classify_vertices(m, s);
  FairOptions off;
  off.remesh = false;
  const FairingResult r0 = fair_interface_mesh(m, s, off);
  EXPECT_EQ(r0.stats.angles_after.min_deg, before) << "without remeshing the sliver stays";
  const FairingResult r = fair_interface_mesh(m, s);
  expect_valid(r.mesh, &s);
  EXPECT_GT(r.stats.edges_flipped + r.stats.edges_collapsed, 0u);
  EXPECT_GT(r.stats.angles_after.min_deg, 2 * before)
      << before << " -> " << r.stats.angles_after.min_deg;
  for (std::size_t i = 0; i < m.vertices.size(); ++i)
    if (c[i].on_section) {
      EXPECT_EQ(r.mesh.vertices[i], m.vertices[i]) << i;
    }
  EXPECT_EQ(r.stats.angles_before.min_deg, before);
  // Every label keeps its volume exactly: the sliver lies in the flat top face.
  EXPECT_NEAR(volume(r.mesh, 2), volume(m, 2), 1e-9);
  // Flips alone (no collapses) raise it too.
  FairOptions flips_only;
  flips_only.collapse_below_deg = 0;
  const FairingResult rf = fair_interface_mesh(m, s, flips_only);
  expect_valid(rf.mesh, &s);
  EXPECT_EQ(rf.stats.edges_collapsed, 0u);
  EXPECT_GT(rf.stats.edges_flipped, 0u);
  EXPECT_GT(rf.stats.angles_after.min_deg, before);
  EXPECT_EQ(rf.mesh.triangles.size(), m.triangles.size());
}

// A contour edge whose flip would raise the minimum angle is never flipped: the validator
// requires contour edges as mesh edges. A 4 × 4 × 3 block of label 1 standing on the
// section z = 0 (its bottom face lies in the plane, inside the known region): the contour
// edge (0,1,0)-(0,2,0) between the bottom face and the wall x = 0 has both triangles on one
// side of the plane (the side rule does not protect it); only "never an edge between two
// vertices on a known region" does. The wall vertex above it is pulled down to make the wall
// triangle a flat cap, and the normal limit is lifted so that the 90° crease may be flipped.
TEST(FairInterfaceMesh, RemeshingNeverFlipsAContourEdge) {
  InterfaceMesh m = voxel_mesh(4, 4, 3, [](int, int, int) { return Label(1); });
  sections::SectionSet s = no_sections({{-2, -2, -2}, {6, 6, 5}});
  sections::Section q;
  q.id = "z0";
  q.origin = {0, 0, 0};
  q.known = std::vector<Polygon2WithHoles>{{{{-1, -1}, {5, -1}, {5, 5}, {-1, 5}}, {}}};
  q.regions.push_back({1, {{{0, 0}, {4, 0}, {4, 4}, {0, 4}}, {}}});
  s.sections.push_back(q);
  sections::validate_sections(s, "test");
  const std::int32_t a = vertex_at(m, {0, 1, 0}), b = vertex_at(m, {0, 2, 0}), w = vertex_at(m, {0, 2, 1});
  ASSERT_GE(a, 0);
  ASSERT_GE(b, 0);
  ASSERT_GE(w, 0);
  ASSERT_TRUE(has_edge(m, a, b));
  m.vertices[w] = {0, 1.5, 0.1};  // within its star's convex hexagon on the wall
  expect_valid(m, &s);
  const std::vector<VertexConstraint> c = classify_vertices(m, s);
  ASSERT_TRUE(c[a].on_section && c[b].on_section);
  FairOptions o;
  o.collapse_below_deg = 0;  // flips only: the moved vertex stays
  o.flip_max_normal_deg = 180;
  const FairingResult r = fair_interface_mesh(m, s, o);
  expect_valid(r.mesh, &s);
  EXPECT_TRUE(has_edge(r.mesh, a, b)) << "the contour edge was flipped";
  EXPECT_GT(r.stats.edges_flipped, 0u) << "other edges around the moved vertex are flipped";
  for (std::size_t i = 0; i < m.vertices.size(); ++i)
    if (c[i].on_section) {
      EXPECT_EQ(r.mesh.vertices[i], m.vertices[i]) << i;
    }
}

// Remeshing on the phantom-like exact partition of a sphere is covered by
// fair_reconstruction_test.cpp (every FairSphere case runs with the default remeshing).

// The level's defaults fill only what the options leave open (fair.h, resolved): a value
// set by hand wins, 0 included (--fair-max-move 0 = no bound, also with full).
TEST(FairOptionsResolved, LevelDefaultsFillOnlyWhatIsLeftOpen) {
  FairOptions light;
  const FairOptions l = resolved(light);
  EXPECT_EQ(l.iterations, 10);
  EXPECT_EQ(l.max_move_fraction, 1.0);
  EXPECT_EQ(l.closed_cap_fraction, -1.0);
  FairOptions full;
  full.level = FairLevel::full;
  const FairOptions f = resolved(full);
  EXPECT_EQ(f.iterations, 60);
  EXPECT_EQ(f.max_move_fraction, 3.0);
  EXPECT_EQ(f.closed_cap_fraction, 3.0);
  EXPECT_FALSE(f.split_long_edges);
  full.iterations = 5;
  full.max_move_fraction = 0;
  full.closed_cap_fraction = -1;
  const FairOptions g = resolved(full);
  EXPECT_EQ(g.iterations, 5);
  EXPECT_EQ(g.max_move_fraction, 0.0);
  EXPECT_EQ(g.closed_cap_fraction, -1.0);
}

TEST(ParseFairLevel, AcceptsTheThreeLevelsAndRejectsOthersNamingTheField) {
  EXPECT_EQ(parse_fair_level("none"), FairLevel::none);
  EXPECT_EQ(parse_fair_level("light"), FairLevel::light);
  EXPECT_EQ(parse_fair_level("full"), FairLevel::full);
  try {
    parse_fair_level("medium");
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_EQ(e.field, "--fair");
    EXPECT_NE(std::string(e.what()).find("medium"), std::string::npos);
  }
}

TEST(FairCli, FairsAFolderAndTheResultValidatesWithItsSections) {
  namespace fs = std::filesystem;
  const fs::path d = fs::temp_directory_path() / ("xsect_fair_cli_" + std::to_string(::getpid()));
  fs::remove_all(d);
  const sections::SectionSet s = sections_through_boxes();
  io::write_output_meshes(stacked_boxes(), (d / "in").string(), {io::MeshFormat::ply}, s.labels);
  sections::write_sections_json(s, (d / "in" / "sections.json").string());
  const auto r = test::run_cli("fair '" + (d / "in").string() + "' -o '" + (d / "out").string() +
                               "' --fair light --fair-cap 0.1 -q");  // caps only here: let them move
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(fs::exists(d / "out" / "label_1.ply"));
  EXPECT_TRUE(fs::exists(d / "out" / "label_2.ply"));
  const auto rep = nlohmann::json::parse(test::slurp(d / "out" / "fairing.json"));
  EXPECT_EQ(rep["options"]["fair"], "light");
  EXPECT_EQ(rep["options"]["cap_move_fraction"].get<double>(), 0.1);
  EXPECT_EQ(rep["options"]["keep_volume"], true);  // the default, and the opt-in options, are recorded
  EXPECT_EQ(rep["options"]["toward_interpolant"], false);
  EXPECT_EQ(rep["options"]["closed_cap_fraction"].get<double>(), -1.0);
  EXPECT_TRUE(rep.at("volume").contains("max_relative_change"));
  EXPECT_EQ(rep["vertices"]["fixed_on_section"], 16);
  EXPECT_GT(rep["moves"]["max_mm"].get<double>(), 0.05);
  EXPECT_LT(rep["roughness"]["after"].get<double>(), rep["roughness"]["before"].get<double>());
  const auto v = test::run_cli("validate '" + (d / "out").string() + "' --sections '" +
                               (d / "out" / "sections.json").string() + "'");
  EXPECT_EQ(v.exit_code, 0) << v.out << v.err;
  EXPECT_EQ(rep["options"]["target_sigma_mm"].get<double>(), 0.0);  // the target surface is opt-in
  // The target surface: its parameters are recorded and the result validates.
  const auto rt = test::run_cli("fair '" + (d / "in").string() + "' -o '" + (d / "out_t").string() +
                                "' --fair-cap 0.1 --fair-target 0.5 -q");  // sigma below the blocks' 2 mm half-width
  ASSERT_EQ(rt.exit_code, 0) << rt.err;
  const auto rept = nlohmann::json::parse(test::slurp(d / "out_t" / "fairing.json"));
  EXPECT_EQ(rept["options"]["target_sigma_mm"].get<double>(), 0.5);
  EXPECT_EQ(rept["options"]["target_spacing_mm"].get<double>(), 0.25);
  EXPECT_GT(rept["options"]["target_grid_voxels"].get<long>(), 0);
  EXPECT_EQ(rept["options"]["target_steps"].get<int>(), 4);
  EXPECT_GT(rept["moves"]["target_moves"].get<long>(), 0);
  const auto vt = test::run_cli("validate '" + (d / "out_t").string() + "' --sections '" +
                                (d / "out_t" / "sections.json").string() + "'");
  EXPECT_EQ(vt.exit_code, 0) << vt.out << vt.err;
  // Remeshing: on by default and recorded; --fair-remesh off switches it off.
  EXPECT_EQ(rep["options"]["remesh"], true);
  EXPECT_EQ(rep["options"]["flip_max_normal_deg"].get<double>(), 5.0);
  EXPECT_TRUE(rep.at("mesh").contains("edges_flipped"));
  EXPECT_TRUE(rep.at("mesh").contains("edges_collapsed"));
  const auto ro = test::run_cli("fair '" + (d / "in").string() + "' -o '" + (d / "out_o").string() +
                                "' --fair-remesh off -q");
  ASSERT_EQ(ro.exit_code, 0) << ro.err;
  const auto repo = nlohmann::json::parse(test::slurp(d / "out_o" / "fairing.json"));
  EXPECT_EQ(repo["options"]["remesh"], false);
  EXPECT_EQ(repo["mesh"]["edges_flipped"], 0);
  EXPECT_EQ(test::run_cli("fair '" + (d / "in").string() + "' --fair-remesh maybe").exit_code, 2);
  const auto bad = test::run_cli("fair '" + (d / "in").string() + "' --fair medium");
  EXPECT_EQ(bad.exit_code, 2);
  fs::remove_all(d);
}

}  // namespace
}  // namespace xsect::fairing
