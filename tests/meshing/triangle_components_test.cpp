// tests for xsect/meshing/triangle_components.h
#include "xsect/meshing/triangle_components.h"

#include <gtest/gtest.h>

#include "io/test_meshes.h"

using namespace xsect;
using namespace xsect::meshing;

TEST(TriangleComponents, NumbersComponentsInTheOrderOfTheirFirstTriangle) {
  testmesh::Builder b;  // three boxes apart, the second one's triangles first in the list
  b.box({5, 0, 0}, {6, 1, 1}, 1, 0);
  b.box({0, 0, 0}, {1, 1, 1}, 1, 0);
  b.box({10, 0, 0}, {11, 1, 1}, 1, 0);
  std::vector<Tri> tris = b.m.triangles;
  std::rotate(tris.begin(), tris.begin() + 12, tris.begin() + 24);  // box 2 first, then box 1
  const TriangleComponents c = triangle_components(tris);
  ASSERT_EQ(c.count, 3u);
  ASSERT_EQ(c.of.size(), 36u);
  for (std::size_t i = 0; i < 36; ++i) EXPECT_EQ(c.of[i], std::int32_t(i / 12)) << "triangle " << i;
}

TEST(TriangleComponents, JoinsAtNonManifoldEdgesUnlessTheEdgeRuleSaysNo) {
  testmesh::Builder b;  // two cubes sharing only the edge x = y = 1: 4 triangles on it
  b.box({0, 0, 0}, {1, 1, 1}, 1, 0);
  b.box({1, 1, 0}, {2, 2, 1}, 1, 0);
  EXPECT_EQ(triangle_components(b.m.triangles).count, 1u);
  const TriangleComponents manifold =
      triangle_components(b.m.triangles, [](const EdgeTriangles& e) { return e.size() == 2; });
  EXPECT_EQ(manifold.count, 2u);
  EXPECT_EQ(manifold.of.front(), 0);
  EXPECT_EQ(manifold.of.back(), 1);
  const TriangleComponents none = triangle_components(b.m.triangles, [](const EdgeTriangles&) { return false; });
  EXPECT_EQ(none.count, b.m.triangles.size());
}

TEST(TriangleComponents, EmptyInputHasNoComponent) {
  const TriangleComponents c = triangle_components({});
  EXPECT_EQ(c.count, 0u);
  EXPECT_TRUE(c.of.empty());
}
