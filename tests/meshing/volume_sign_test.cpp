// tests for xsect/meshing/volume_sign.h
#include "xsect/meshing/volume_sign.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "io/test_meshes.h"

using namespace xsect;
using namespace xsect::meshing;

namespace {

/// The tetrahedron (o, o+x, o+y, o+z), faces oriented outward: 6 V = 1 wherever o is.
LabelSurface unit_tetrahedron_at(double o) {
  LabelSurface s;
  s.vertices = {{o, o, o}, {o + 1, o, o}, {o, o + 1, o}, {o, o, o + 1}};
  s.triangles = {{0, 2, 1}, {0, 1, 3}, {0, 3, 2}, {1, 2, 3}};
  return s;
}

void reverse(LabelSurface& s) {
  for (Tri& t : s.triangles) std::swap(t[1], t[2]);
}

}  // namespace

TEST(VolumeSign, CubeIsPositiveAndReversedCubeNegative) {
  LabelSurface s = extract_label_surface(testmesh::unit_cube(), 1);
  EXPECT_EQ(volume_sign(s.vertices, s.triangles), 1);
  reverse(s);
  EXPECT_EQ(volume_sign(s.vertices, s.triangles), -1);
  EXPECT_EQ(volume_sign(s.vertices, {}), 0);
}

TEST(VolumeSign, FarFromTheOriginTheSignIsExactWhereDoublesCancel) {
  // At o = 2^30 each determinant is ~2^90 and the sum is 1: the interval sum contains 0,
  // the rational sum decides. A flat pocket (a triangle and its reverse) is exactly 0.
  const double o = std::ldexp(1.0, 30);
  LabelSurface s = unit_tetrahedron_at(o);
  double naive = 0;
  for (const Tri& t : s.triangles) {
    const Point3 &a = s.vertices[t[0]], &b = s.vertices[t[1]], &c = s.vertices[t[2]];
    naive += a.x * (b.y * c.z - b.z * c.y) - a.y * (b.x * c.z - b.z * c.x) + a.z * (b.x * c.y - b.y * c.x);
  }
  EXPECT_NE(naive, 1.0);  // the doubles do not know (the test would prove nothing otherwise)
  EXPECT_EQ(volume_sign(s.vertices, s.triangles), 1);
  reverse(s);
  EXPECT_EQ(volume_sign(s.vertices, s.triangles), -1);
  const std::vector<Tri> flat = {{0, 1, 2}, {0, 2, 1}};
  EXPECT_EQ(volume_sign(s.vertices, flat), 0);
}

TEST(VolumeSign, GroupsSumTheirOwnOrientedTerms) {
  const LabelSurface s = unit_tetrahedron_at(std::ldexp(1.0, 30));
  std::vector<VolumeTerm> terms;
  for (std::int32_t t = 0; t < 4; ++t) {
    terms.push_back({t, 0, 1});    // group 0: the tetrahedron
    terms.push_back({t, 1, -1});   // group 1: reversed
    if (t == 0) terms.push_back({t, 2, 1});  // group 2: one face, open (nonzero)
  }
  terms.push_back({0, 3, 1});  // group 3: a face and its reverse
  terms.push_back({0, 3, -1});
  EXPECT_EQ(volume_signs(s.vertices, s.triangles, terms, 5), (std::vector<int>{1, -1, -1, 0, 0}));
}

TEST(VolumeSign, AMillionTrianglesNeedNoDeepRecursion) {
  // Summing CGAL::Epeck numbers one by one built an expression chain whose recursive
  // destructor overflowed the stack on a 465,496-triangle label surface (the whole frog
  // volume, 131 sections). A closed grid of 1,080,000 triangles.
  const int n = 300;
  LabelSurface s;
  auto id = [&](int f, int i, int j) { return std::int32_t((f * (n + 1) + i) * (n + 1) + j); };
  // Six faces of [0, n]^3, each an (n+1)^2 grid of its own vertices; shared edges are not
  // welded, which does not matter for the determinant sum of a closed (if unwelded) cube.
  for (int f = 0; f < 6; ++f)
    for (int i = 0; i <= n; ++i)
      for (int j = 0; j <= n; ++j) {
        const double a = i, b = j, c = (f % 2) ? n : 0;
        const int axis = f / 2;  // normal axis
        Point3 p{};
        if (axis == 0) p = {c, a, b};
        else if (axis == 1) p = {b, c, a};
        else p = {a, b, c};
        s.vertices.push_back(p);
      }
  for (int f = 0; f < 6; ++f)
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < n; ++j) {
        const std::int32_t v00 = id(f, i, j), v10 = id(f, i + 1, j), v11 = id(f, i + 1, j + 1), v01 = id(f, i, j + 1);
        // (a, b) -> axis coordinates are cyclic, so (a x b) points along +axis.
        if (f % 2) {
          s.triangles.push_back({v00, v10, v11});
          s.triangles.push_back({v00, v11, v01});
        } else {
          s.triangles.push_back({v00, v11, v10});
          s.triangles.push_back({v00, v01, v11});
        }
      }
  ASSERT_EQ(s.triangles.size(), 1080000u);
  EXPECT_EQ(volume_sign(s.vertices, s.triangles), 1);
  reverse(s);
  EXPECT_EQ(volume_sign(s.vertices, s.triangles), -1);
}
