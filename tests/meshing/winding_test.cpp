// tests for xsect/meshing/winding.h
#include "xsect/meshing/winding.h"

#include <gtest/gtest.h>

#include "io/test_meshes.h"

using namespace xsect;
using namespace xsect::meshing;

namespace {

/// A query triangle in the plane z = z0 with centroid (cx, cy, z0), normal +z (up) or -z.
WindingQuery flat_query(double cx, double cy, double z0, bool up) {
  WindingQuery q{{cx - 0.25, cy - 0.25, z0}, {cx + 0.25, cy - 0.25, z0}, {cx, cy + 0.5, z0}};
  if (!up) std::swap(q.b, q.c);
  return q;
}

}  // namespace

TEST(WindingInFront, CountsOneInsideAndZeroOutsideEvenWhenTheRayMeetsADiagonalEdge) {
  const LabelSurface s = extract_label_surface(testmesh::unit_cube(), 1);
  // The rays from (0.5, 0.5, .) along z meet the top and bottom faces exactly on the
  // diagonals that split them into triangles (the simulated perturbation decides).
  const std::vector<std::int64_t> w = winding_in_front(
      s.vertices, s.triangles,
      {flat_query(0.5, 0.5, 0.5, true), flat_query(0.5, 0.5, 0.5, false), flat_query(0.5, 0.5, 2, false),
       flat_query(0.5, 0.5, -1, true), flat_query(3, 3, 0.5, true), flat_query(0.5, 0.25, 0, true)});
  EXPECT_EQ(w, (std::vector<std::int64_t>{1, 1, 0, 0, 0, kWindingUndecided}));  // last: on the bottom face
}

TEST(WindingInFront, InFrontOfAFaceTriangleIsOutsideAndBehindItInside) {
  const LabelSurface s = extract_label_surface(testmesh::unit_cube(), 1);
  std::vector<WindingQuery> q;
  for (std::size_t t = 0; t < s.triangles.size(); ++t) {
    const Tri& f = s.triangles[t];
    q.push_back({s.vertices[f[0]], s.vertices[f[1]], s.vertices[f[2]], std::int32_t(t)});   // front: out
    q.push_back({s.vertices[f[0]], s.vertices[f[2]], s.vertices[f[1]], std::int32_t(t)});   // reversed: in
  }
  const std::vector<std::int64_t> w = winding_in_front(s.vertices, s.triangles, q);
  for (std::size_t i = 0; i < q.size(); ++i) EXPECT_EQ(w[i], i % 2 == 0 ? 0 : 1) << "query " << i;
  // Without skipping its own triangle the centroid lies on the surface.
  q[0].skip = -1;
  EXPECT_EQ(winding_in_front(s.vertices, s.triangles, {q[0]}).front(), kWindingUndecided);
}

TEST(WindingInFront, NestedAndInvertedSurfacesAddUp) {
  testmesh::Builder b;  // box [0,3]^3 out, [1,2]^3 out again (covered twice)
  b.box({0, 0, 0}, {3, 3, 3}, 1, 0);
  b.box({1, 1, 1}, {2, 2, 2}, 1, 0);
  const LabelSurface twice = extract_label_surface(b.m, 1);
  EXPECT_EQ(winding_in_front(twice.vertices, twice.triangles, {flat_query(1.6, 1.4, 1.5, true)}).front(), 2);
  testmesh::Builder c;  // the inner box inverted: a cavity
  c.box({0, 0, 0}, {3, 3, 3}, 1, 0);
  c.box({1, 1, 1}, {2, 2, 2}, 0, 1);
  const LabelSurface cavity = extract_label_surface(c.m, 1);
  EXPECT_EQ(winding_in_front(cavity.vertices, cavity.triangles,
                             {flat_query(1.6, 1.4, 1.5, false), flat_query(0.5, 0.4, 1.5, true)}),
            (std::vector<std::int64_t>{0, 1}));
}

TEST(WindingInFront, DegenerateQueryTriangleIsUndecided) {
  const LabelSurface s = extract_label_surface(testmesh::unit_cube(), 1);
  const WindingQuery q{{0, 0, 5}, {1, 1, 5}, {2, 2, 5}};
  EXPECT_EQ(winding_in_front(s.vertices, s.triangles, {q}).front(), kWindingUndecided);
}
