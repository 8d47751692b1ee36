// tests for xsect/eval/validate_output.h: validate_interface_mesh, validate_label_surface.
// Each test first accepts a good mesh, then rejects it broken on purpose with the right check.
#include "xsect/eval/validate_output.h"

#include <gtest/gtest.h>

#include <pthread.h>

#include <array>

#include "io/test_meshes.h"

using namespace xsect;
using namespace xsect::eval;
using meshing::InterfaceMesh;
using testmesh::Builder;

namespace {

bool has_check(const ValidationResult& r, const std::string& check) {
  for (const auto& i : r.issues)
    if (i.check == check) return true;
  return false;
}

std::string dump(const ValidationResult& r) {
  std::string s;
  for (const auto& i : r.issues) s += i.check + ": " + i.where + ": " + i.message + "\n";
  return s;
}

/// One section through the plane z = z0 with axes x, y; `known` = nullopt: the whole plane.
sections::SectionSet section_z(double z0, std::vector<sections::Region> regions,
                               std::optional<std::vector<Polygon2WithHoles>> known = std::nullopt) {
  sections::SectionSet s;
  s.labels = {{1, "one", {1, 0, 0}}, {2, "two", {0, 1, 0}}};
  sections::Section q;
  q.id = "s0";
  q.origin = {0, 0, z0};
  q.u = {1, 0, 0};
  q.v = {0, 1, 0};
  q.known = std::move(known);
  q.regions = std::move(regions);
  s.sections.push_back(q);
  return s;
}

sections::Region region(sections::Label l, Ring2 outer) { return {l, {std::move(outer), {}}}; }

}  // namespace

TEST(ValidateInterfaceMesh, AcceptsTwoCubesSharingAFaceAndACubeWithACavity) {
  const ValidationResult a = validate_interface_mesh(testmesh::two_cubes_sharing_a_face());
  EXPECT_TRUE(a.ok()) << dump(a);
  const ValidationResult b = validate_interface_mesh(testmesh::cube_with_cavity());
  EXPECT_TRUE(b.ok()) << dump(b);
}

TEST(ValidateInterfaceMesh, AcceptsALabelTouchingItselfAlongAnEdge) {
  Builder b;  // two label-1 cubes sharing only the edge x = y = 1: 4 triangles on that edge
  b.box({0, 0, 0}, {1, 1, 1}, 1, 0);
  b.box({1, 1, 0}, {2, 2, 1}, 1, 0);
  const ValidationResult r = validate_interface_mesh(b.m);
  EXPECT_TRUE(r.ok()) << dump(r);
}

TEST(ValidateInterfaceMesh, RejectsAHoleAsNotClosed) {
  InterfaceMesh m = testmesh::two_cubes_sharing_a_face();
  ASSERT_TRUE(validate_interface_mesh(m).ok());
  m.triangles.pop_back();
  m.label_back.pop_back();
  m.label_front.pop_back();
  m.owner.pop_back();
  const ValidationResult r = validate_interface_mesh(m);
  EXPECT_TRUE(has_check(r, "closed")) << dump(r);
  EXPECT_EQ(r.issues.front().where, "label 2");
}

TEST(ValidateInterfaceMesh, RejectsAFlippedTriangleAsNotOriented) {
  InterfaceMesh m = testmesh::unit_cube();
  ASSERT_TRUE(validate_interface_mesh(m).ok());
  std::swap(m.triangles[4][1], m.triangles[4][2]);
  const ValidationResult r = validate_interface_mesh(m);
  EXPECT_TRUE(has_check(r, "oriented")) << dump(r);
  EXPECT_FALSE(has_check(r, "closed")) << dump(r);
}

TEST(ValidateInterfaceMesh, RejectsASurfaceFoldedThroughItself) {
  Builder b;  // one label made of two interpenetrating boxes: closed and oriented, but folded
  b.box({0, 0, 0}, {2, 2, 2}, 1, 0);
  ASSERT_TRUE(validate_interface_mesh(b.m).ok());
  b.box({1, 1, 1}, {3, 3, 3}, 1, 0);
  const ValidationResult r = validate_interface_mesh(b.m);
  EXPECT_TRUE(has_check(r, "self_intersection")) << dump(r);
  EXPECT_FALSE(has_check(r, "overlap")) << dump(r);
  EXPECT_EQ(r.issues.front().where, "label 1");
}

TEST(ValidateInterfaceMesh, RejectsAnInvertedSurfaceByItsVolume) {
  InterfaceMesh m = testmesh::unit_cube();
  ASSERT_TRUE(validate_interface_mesh(m).ok());
  std::swap(m.label_back, m.label_front);  // label 1 now "outside" its faces
  const ValidationResult r = validate_interface_mesh(m);
  EXPECT_TRUE(has_check(r, "volume")) << dump(r);
  EXPECT_FALSE(has_check(r, "oriented")) << dump(r);
}

TEST(ValidateInterfaceMesh, RejectsAnInvertedSeparateComponentButNotACavity) {
  Builder good;  // the cavity wall of label 1 has negative volume, legitimately
  good.box({0, 0, 0}, {3, 3, 3}, 1, 0);
  good.box({1, 1, 1}, {2, 2, 2}, 0, 1);  // an air bubble inside label 1
  const ValidationResult ok = validate_interface_mesh(good.m);
  EXPECT_TRUE(ok.ok()) << dump(ok);
  Builder bad;  // a big box of label 1 and, apart from it, a small one inside out
  bad.box({0, 0, 0}, {3, 3, 3}, 1, 0);
  bad.box({5, 5, 5}, {6, 6, 6}, 0, 1);
  const ValidationResult r = validate_interface_mesh(bad.m);
  EXPECT_TRUE(has_check(r, "volume")) << dump(r);
}

bool has_issue(const ValidationResult& r, const std::string& check, const std::string& where,
               const std::string& text) {
  for (const auto& i : r.issues)
    if (i.check == check && i.where == where && i.message.find(text) != std::string::npos) return true;
  return false;
}

TEST(ValidateInterfaceMesh, RejectsAComponentNestedInsideAnotherOfTheSameLabel) {
  Builder b;  // two positive boxes of label 1, one inside the other: [1,2]^3 covered twice
  b.box({0, 0, 0}, {3, 3, 3}, 1, 0);
  b.box({1, 1, 1}, {2, 2, 2}, 1, 0);
  const ValidationResult r = validate_interface_mesh(b.m);
  EXPECT_TRUE(has_issue(r, "volume", "label 1", "component 1 (1.000000 mm^3) lies inside another part of the label"))
      << dump(r);
  EXPECT_TRUE(has_issue(r, "volume", "label 1", "covered 2 times")) << dump(r);
  EXPECT_FALSE(has_check(r, "self_intersection")) << dump(r);  // no triangles meet
  const ValidationResult alone = validate_label_surface(meshing::extract_label_surface(b.m, 1));
  EXPECT_TRUE(has_issue(alone, "volume", "label 1", "component 1 (1.000000 mm^3) lies inside")) << dump(alone);
}

TEST(ValidateInterfaceMesh, RejectsAPartNestedInsideItsOwnComponentAcrossASharedEdge) {
  // One edge-connected component covering a region twice: box [0,2]^3 of label 1 and, inside
  // it, a label-1 tetrahedron on the box's edge x = y = 0 (4 triangles on that edge). No
  // other component exists to be inside of: a per-component test cannot see it.
  Builder b;
  b.box({0, 0, 0}, {2, 2, 2}, 1, 0);
  const std::array<Point3, 4> v = {Point3{0, 0, 0}, Point3{0, 0, 2}, Point3{1, 0.5, 1}, Point3{0.5, 1, 1}};
  for (int k = 0; k < 4; ++k) {  // face opposite v[k], oriented out (v[k] behind it)
    Point3 p = v[(k + 1) % 4], q = v[(k + 2) % 4], r = v[(k + 3) % 4];
    if (dot(cross(q - p, r - p), v[k] - p) > 0) std::swap(q, r);
    b.tri(p, q, r, 1, 0);
  }
  const ValidationResult r = validate_interface_mesh(b.m);
  EXPECT_TRUE(has_issue(r, "volume", "label 1", "component 0 (8.250000 mm^3) lies inside another part of the label"))
      << dump(r);
  EXPECT_FALSE(has_check(r, "self_intersection")) << dump(r);
  EXPECT_FALSE(has_check(r, "closed") || has_check(r, "oriented")) << dump(r);
  EXPECT_FALSE(validate_label_surface(meshing::extract_label_surface(b.m, 1)).ok());
}

TEST(ValidateInterfaceMesh, AcceptsASolidWithACavityAndAnIslandInTheCavity) {
  Builder b;  // label 1: box [0,5]^3, air cavity [1,4]^3, and inside it a label-1 island [2,3]^3
  b.box({0, 0, 0}, {5, 5, 5}, 1, 0);
  b.box({1, 1, 1}, {4, 4, 4}, 0, 1);
  const ValidationResult cavity = validate_interface_mesh(b.m);
  EXPECT_TRUE(cavity.ok()) << dump(cavity);
  b.box({2, 2, 2}, {3, 3, 3}, 1, 0);
  const ValidationResult island = validate_interface_mesh(b.m);
  EXPECT_TRUE(island.ok()) << dump(island);
  const ValidationResult alone = validate_label_surface(meshing::extract_label_surface(b.m, 1));
  EXPECT_TRUE(alone.ok()) << dump(alone);
  b.box({2.25, 2.25, 2.25}, {2.75, 2.75, 2.75}, 1, 0);  // a fourth level inside the island: twice
  const ValidationResult twice = validate_interface_mesh(b.m);
  EXPECT_TRUE(has_issue(twice, "volume", "label 1", "component 3 (0.125000 mm^3) lies inside")) << dump(twice);
}

TEST(ValidateInterfaceMesh, RejectsACavityWallInsideNoSolidWithAClearMessage) {
  Builder b;  // a box of label 1 and, apart from it, an inverted one (a cavity in nothing)
  b.box({0, 0, 0}, {3, 3, 3}, 1, 0);
  b.box({5, 5, 5}, {6, 6, 6}, 0, 1);
  const ValidationResult r = validate_interface_mesh(b.m);
  EXPECT_TRUE(has_issue(r, "volume", "label 1",
                        "component 1 has negative volume (-1.000000 mm^3) and is not a cavity inside another component"))
      << dump(r);
  const ValidationResult alone = validate_label_surface(meshing::extract_label_surface(b.m, 1));
  EXPECT_TRUE(has_issue(alone, "volume", "label 1", "component 1 has negative volume")) << dump(alone);
}

TEST(ValidateInterfaceMesh, RejectsALabelFloatingInsideAnotherWhoseSidesSayBackground) {
  Builder good;  // label 1 in a cavity of label 2: the island's faces say 1|2... here 1|0 in air
  good.box({0, 0, 0}, {5, 5, 5}, 2, 0);
  good.box({1, 1, 1}, {4, 4, 4}, 0, 2);
  good.box({2, 2, 2}, {3, 3, 3}, 1, 0);
  const ValidationResult ok = validate_interface_mesh(good.m);
  EXPECT_TRUE(ok.ok()) << dump(ok);
  Builder bad;  // no cavity: the label-1 box floats inside label 2, its faces claiming 0 outside
  bad.box({0, 0, 0}, {5, 5, 5}, 2, 0);
  bad.box({2, 2, 2}, {3, 3, 3}, 1, 0);
  const ValidationResult r = validate_interface_mesh(bad.m);
  EXPECT_TRUE(has_check(r, "overlap")) << dump(r);
  EXPECT_TRUE(has_issue(r, "overlap", "triangle 12 (labels 1|0)", "lies inside label 2 (winding number 1")) << dump(r);
  // Each label alone is a valid surface: only the interface mesh knows they overlap.
  EXPECT_TRUE(validate_label_surface(meshing::extract_label_surface(bad.m, 1)).ok());
  EXPECT_TRUE(validate_label_surface(meshing::extract_label_surface(bad.m, 2)).ok());
}

TEST(ValidateInterfaceMesh, RejectsTwoInterpenetratingLabelsAsOverlap) {
  Builder b;
  b.box({0, 0, 0}, {2, 2, 2}, 1, 0);
  b.box({4, 0, 0}, {6, 2, 2}, 2, 0);
  ASSERT_TRUE(validate_interface_mesh(b.m).ok());
  Builder c;
  c.box({0, 0, 0}, {2, 2, 2}, 1, 0);
  c.box({1, 1, 1}, {3, 3, 3}, 2, 0);
  const ValidationResult r = validate_interface_mesh(c.m);
  EXPECT_TRUE(has_check(r, "overlap")) << dump(r);
}

TEST(ValidateInterfaceMesh, RejectsAZeroAreaTriangle) {
  Builder b;
  b.box({0, 0, 0}, {1, 1, 1}, 1, 0);
  ASSERT_TRUE(validate_interface_mesh(b.m).ok());
  // A needle and its reverse: edges balanced, so only the area is wrong.
  b.tri({5, 5, 5}, {6, 5, 5}, {7, 5, 5}, 1, 0);
  b.tri({5, 5, 5}, {7, 5, 5}, {6, 5, 5}, 1, 0);
  const ValidationResult r = validate_interface_mesh(b.m);
  EXPECT_TRUE(has_check(r, "degenerate")) << dump(r);
  EXPECT_EQ(r.issues.size(), 2u) << dump(r);
}

TEST(ValidateInterfaceMesh, RejectsATriangleWithTheSameLabelOnBothSides) {
  InterfaceMesh m = testmesh::two_cubes_sharing_a_face();
  ASSERT_TRUE(validate_interface_mesh(m).ok());
  m.label_front[3] = m.label_back[3];
  const ValidationResult r = validate_interface_mesh(m);
  EXPECT_TRUE(has_check(r, "labels")) << dump(r);
  EXPECT_EQ(r.issues.front().where, "triangle 3");
}

TEST(ValidateInterpolation, AcceptsContoursOnMeshEdgesIncludingASharedInterface) {
  // Section z = 0 is the cubes' bottom face: squares of labels 1 and 2 sharing x = 1.
  const auto s = section_z(0, {region(1, {{0, 0}, {1, 0}, {1, 1}, {0, 1}}),
                               region(2, {{1, 0}, {2, 0}, {2, 1}, {1, 1}})});
  const ValidationResult r = validate_interface_mesh(testmesh::two_cubes_sharing_a_face(), &s);
  EXPECT_TRUE(r.ok()) << dump(r);
}

TEST(ValidateInterpolation, RejectsAContourEdgeBetweenMeshVerticesThatNoMeshEdgeCovers) {
  // Bottom face of the unit cube is split along (0,0)-(1,1); that diagonal is covered.
  const InterfaceMesh m = testmesh::unit_cube();
  const auto good = section_z(0, {region(1, {{0, 0}, {1, 0}, {1, 1}})});
  EXPECT_TRUE(validate_interface_mesh(m, &good).ok()) << dump(validate_interface_mesh(m, &good));
  // The other diagonal (1,0)-(0,1) has mesh vertices at both ends but no mesh edge.
  const auto bad = section_z(0, {region(1, {{0, 0}, {1, 0}, {0, 1}})});
  const ValidationResult r = validate_interface_mesh(m, &bad);
  ASSERT_EQ(r.issues.size(), 1u) << dump(r);
  EXPECT_EQ(r.issues[0].check, "interpolation");
  EXPECT_EQ(r.issues[0].where, "section 's0' region 0 edge 1");
}

TEST(ValidateInterpolation, RejectsAContourEdgeOffTheMesh) {
  const InterfaceMesh m = testmesh::unit_cube();
  const auto bad = section_z(0, {region(1, {{0, 0}, {1, 0}, {1, 0.5}, {0, 0.5}})});
  const ValidationResult r = validate_interface_mesh(m, &bad);
  EXPECT_TRUE(has_check(r, "interpolation")) << dump(r);
}

TEST(ValidateInterpolation, IgnoresContourEdgesOnTheKnownRegionBoundary) {
  // Known only for y <= 0.5: the region's edge y = 0.5 has unknown space on one side.
  const InterfaceMesh m = testmesh::unit_cube();
  const std::vector<Polygon2WithHoles> known = {{{{-1, -1}, {2, -1}, {2, 0.5}, {-1, 0.5}}, {}}};
  const auto s = section_z(0, {region(1, {{0, 0}, {1, 0}, {1, 0.5}, {0, 0.5}})}, known);
  const ValidationResult r = validate_interface_mesh(m, &s);
  // The side edges x = 0, x = 1 from y = 0 to 0.5 lie on cube edges but end at (x, 0.5),
  // which is no mesh vertex: they are reported; the y = 0.5 edge is not.
  for (const auto& i : r.issues) EXPECT_NE(i.where, "section 's0' region 0 edge 2") << dump(r);
  const auto whole = section_z(0, {region(1, {{0, 0}, {1, 0}, {1, 1}, {0, 1}})}, known);
  EXPECT_TRUE(validate_interface_mesh(m, &whole).ok()) << dump(validate_interface_mesh(m, &whole));
}

TEST(ValidateLabelSurface, AcceptsAClosedCubeAndRejectsItsDefects) {
  const meshing::LabelSurface cube = meshing::extract_label_surface(testmesh::unit_cube(), 1);
  EXPECT_TRUE(validate_label_surface(cube).ok());
  meshing::LabelSurface inverted = cube;
  for (auto& t : inverted.triangles) std::swap(t[1], t[2]);
  EXPECT_TRUE(has_check(validate_label_surface(inverted), "volume"));
  meshing::LabelSurface holed = cube;
  holed.triangles.pop_back();
  EXPECT_TRUE(has_check(validate_label_surface(holed), "closed"));
  Builder b;
  b.box({0, 0, 0}, {2, 2, 2}, 1, 0);
  b.box({1, 1, 1}, {3, 3, 3}, 1, 0);
  EXPECT_TRUE(has_check(validate_label_surface(meshing::extract_label_surface(b.m, 1)),
                        "self_intersection"));
}

namespace {

/// The cube [0, n]^3 of label 1 in label 0, each face an n x n grid of quads (welded).
InterfaceMesh grid_cube(int n) {
  Builder b;
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) {
      const double a = i, a1 = i + 1, c = j, c1 = j + 1, N = n;
      b.quad({0, a, c}, {0, a, c1}, {0, a1, c1}, {0, a1, c}, 1, 0);  // -x
      b.quad({N, a, c}, {N, a1, c}, {N, a1, c1}, {N, a, c1}, 1, 0);  // +x
      b.quad({a, 0, c}, {a1, 0, c}, {a1, 0, c1}, {a, 0, c1}, 1, 0);  // -y
      b.quad({a, N, c}, {a, N, c1}, {a1, N, c1}, {a1, N, c}, 1, 0);  // +y
      b.quad({a, c, 0}, {a, c1, 0}, {a1, c1, 0}, {a1, c, 0}, 1, 0);  // -z
      b.quad({a, c, N}, {a1, c, N}, {a1, c1, N}, {a, c1, N}, 1, 0);  // +z
    }
  return b.m;
}

}  // namespace

TEST(ValidateLabelSurface, StackUseDoesNotGrowWithTheTriangleCount) {
  // The volume check summed CGAL::Epeck numbers one by one: an expression chain as long as
  // the surface, whose recursive destructor overflowed the 8 MB stack on the whole-frog
  // output (465,496 triangles in one label). Here 43,200 triangles validated on a thread
  // with a 512 KB stack (the old chain needed several MB).
  const InterfaceMesh m = grid_cube(60);
  ASSERT_EQ(m.triangles.size(), 43200u);
  const meshing::LabelSurface s = meshing::extract_label_surface(m, 1);
  struct Job {
    const meshing::LabelSurface* s;
    bool ok = false;
    std::string issues;
  } job;
  job.s = &s;
  pthread_attr_t attr;
  ASSERT_EQ(pthread_attr_init(&attr), 0);
  ASSERT_EQ(pthread_attr_setstacksize(&attr, 512 * 1024), 0);
  pthread_t th;
  ASSERT_EQ(pthread_create(
                &th, &attr,
                [](void* p) -> void* {
                  auto* j = static_cast<Job*>(p);
                  const ValidationResult r = validate_label_surface(*j->s);
                  j->ok = r.ok();
                  j->issues = dump(r);
                  return nullptr;
                },
                &job),
            0);
  ASSERT_EQ(pthread_join(th, nullptr), 0);
  pthread_attr_destroy(&attr);
  EXPECT_TRUE(job.ok) << job.issues;
}
