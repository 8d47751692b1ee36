// White-box tests of the rounding of the exact conforming mesh to doubles
// (internal/rounding.h): hand-made exact meshes whose nearest doubles are defective.
#include <gtest/gtest.h>

#include "internal/rounding.h"
#include "xsect/eval/validate_output.h"

namespace xsect::core::internal {
namespace {

/// A tetrahedron (label 1 inside, 0 outside) with corners a, b, d on z = 0 and apex e; the
/// bottom face holds an extra exact point c, 1e-20 above the edge ab inside the face. Its
/// nearest double lies on ab, so the sliver (a, b, c) is degenerate on the doubles.
ExactMesh sliver_tetrahedron() {
  const K::Point_3 a(1, 1, 0), b(3, 1, 0), d(2, 3, 0), e(2, 2, 2);
  const K::Point_3 c(2, FT(1) + FT(1) / FT(1e20), 0);
  ExactMesh m;
  m.points = {a, b, c, d, e};
  const K::Point_3 inside(2, 2, 0.5);
  auto face = [&](std::vector<std::array<int, 3>> tris) {
    ExactGroup g;
    const auto& p = m.points;
    g.plane = K::Plane_3(p[std::size_t(tris[0][0])], p[std::size_t(tris[0][1])], p[std::size_t(tris[0][2])]);
    if (g.plane.has_on_positive_side(inside)) g.plane = g.plane.opposite();  // normal points out
    g.back = 1;
    g.front = 0;
    for (auto t : tris) {
      const K::Vector_3 n = CGAL::cross_product(p[std::size_t(t[1])] - p[std::size_t(t[0])],
                                                p[std::size_t(t[2])] - p[std::size_t(t[0])]);
      if (CGAL::is_negative(n * g.plane.orthogonal_vector())) std::swap(t[1], t[2]);
      g.tris.push_back({t[0], t[1], t[2]});
    }
    m.groups.push_back(std::move(g));
  };
  face({{0, 1, 2}, {1, 3, 2}, {3, 0, 2}});  // bottom, split at c
  face({{0, 1, 4}});
  face({{1, 3, 4}});
  face({{3, 0, 4}});
  return m;
}

TEST(Rounding, NearestDoublesOfTheSliverAreDegenerate) {
  const ExactMesh m = sliver_tetrahedron();
  EXPECT_EQ(CGAL::to_double(m.points[2].y()), 1.0);  // c rounds onto the edge ab
  EXPECT_FALSE(CGAL::collinear(m.points[0], m.points[1], m.points[2]));  // exactly it is not
}

TEST(Rounding, VertexOnAnEdgeAfterRoundingIsInsertedIntoIt) {
  RoundingReport rr;
  const meshing::InterfaceMesh out = round_exact_mesh(sliver_tetrahedron(), rr);
  EXPECT_TRUE(rr.defects.empty()) << rr.defects.front();
  EXPECT_GE(rr.repairs, 1u);
  EXPECT_EQ(rr.max_collapse, 0.0);  // repaired by inserting c into ab, nothing moved
  EXPECT_EQ(out.vertices.size(), 5u);
  EXPECT_EQ(out.triangles.size(), 6u);  // sliver gone, the side face (a, b, e) split at c
  const eval::ValidationResult v = eval::validate_interface_mesh(out, nullptr);
  for (const auto& i : v.issues) ADD_FAILURE() << i.check << " " << i.where << ": " << i.message;
}

TEST(Rounding, ARepairWithinTheOutputPrecisionOfAContourEdgeIsAllowed) {
  // The same sliver with ab an input contour edge: inserting c (whose doubles lie on ab)
  // into ab keeps the edge covered at the output precision, so the repair still runs and
  // the output covers ab by a -> c -> b. (Edits that would leave a covered contour edge
  // uncovered are refused: stress seed 44, reconstruct_scenes_test.cpp.)
  ExactMesh m = sliver_tetrahedron();
  m.contour_edges = {{0, 1, 0}};
  m.contour = {1, 1, 0, 0, 0};
  RoundingReport rr;
  const meshing::InterfaceMesh out = round_exact_mesh(m, rr);
  EXPECT_TRUE(rr.defects.empty()) << rr.defects.front();
  EXPECT_GE(rr.repairs, 1u);
  EXPECT_EQ(out.triangles.size(), 6u);
  auto vertex = [&](double x, double y, double z) {
    for (std::size_t i = 0; i < out.vertices.size(); ++i)
      if (out.vertices[i] == Point3{x, y, z}) return int(i);
    return -1;
  };
  const int a = vertex(1, 1, 0), b = vertex(3, 1, 0), c = vertex(2, 1, 0);
  ASSERT_TRUE(a >= 0 && b >= 0 && c >= 0);
  bool ac = false, cb = false;
  for (const auto& t : out.triangles)
    for (int k = 0; k < 3; ++k) {
      const int p = t[std::size_t(k)], q = t[std::size_t((k + 1) % 3)];
      ac = ac || (p == a && q == c) || (p == c && q == a);
      cb = cb || (p == c && q == b) || (p == b && q == c);
    }
  EXPECT_TRUE(ac && cb);
}

TEST(Rounding, ValidExactMeshIsLeftAlone) {
  ExactMesh m = sliver_tetrahedron();
  m.points[2] = K::Point_3(2, 1.5, 0);  // well inside the bottom face
  RoundingReport rr;
  const meshing::InterfaceMesh out = round_exact_mesh(m, rr);
  EXPECT_EQ(rr.repairs, 0u);
  EXPECT_TRUE(rr.defects.empty());
  EXPECT_EQ(out.triangles.size(), 6u);
  EXPECT_TRUE(eval::validate_interface_mesh(out, nullptr).issues.empty());
}

}  // namespace
}  // namespace xsect::core::internal
