// The conforming exact mesh (internal/conform_mesh.h) on hand-made interface regions.
#include <gtest/gtest.h>

#include <CGAL/intersections.h>

#include <cstdint>
#include <set>

#include "common/lcg.h"
#include "internal/conform_mesh.h"
#include "internal/polyhedron_convex.h"

namespace xsect::core::internal {
namespace {

/// Twice the exact area of a triangle, signed by the normal of `plane`.
FT signed_area2(const K::Point_3& a, const K::Point_3& b, const K::Point_3& c, const K::Plane_3& plane) {
  return CGAL::cross_product(b - a, c - a) * plane.orthogonal_vector();
}

struct Scene {
  PlaneTable t;
  std::vector<InterfaceRegion> regions;
  // Coordinates that are not short binary fractions: the planes' integer coefficients and
  // the vertices' homogeneous coordinates have many digits.
  const double x[3] = {0.1, 0.35, 0.7}, y[3] = {0.1, 0.3, 0.9}, z1 = 0.45;

  int plane(double a, double b, double c, double d) { return t.intern(K::Plane_3(a, b, c, d)).id; }

  /// A rectangle on plane `on` with edges on the planes `e` (edge k from vertex k to k+1).
  void add(int on, const std::array<int, 4>& e, std::int32_t back, std::int32_t front) {
    InterfaceRegion r;
    for (int k = 0; k < 4; ++k) r.loop.push_back(three_plane_point({on, e[(k + 3) % 4], e[k]}, t));
    r.edge.assign(e.begin(), e.end());
    r.plane = {on, false};
    r.back = back;
    r.front = front;
    regions.push_back(std::move(r));
  }

  Scene() {
    const int z0 = plane(0, 0, 1, 0), zt = plane(0, 0, 1, -z1);
    int px[3], py[3];
    for (int i = 0; i < 3; ++i) {
      px[i] = plane(1, 0, 0, -x[i]);
      py[i] = plane(0, 1, 0, -y[i]);
    }
    // On z = 0 (normal +z): A = [x0, x2] x [y0, y1] (labels 0 | 1); B, C = [x0, x1] and
    // [x1, x2] x [y1, y2] (labels 0 | 2, one group: their common edge cancels).
    add(z0, {py[0], px[2], py[1], px[0]}, 0, 1);
    add(z0, {py[1], px[1], py[2], px[0]}, 0, 2);
    add(z0, {py[1], px[2], py[2], px[1]}, 0, 2);
    // On x = x1 (normal +x): the wall D = [y1, y2] x [0, z1]; its corners (x1, y1, 0) and
    // (x1, y2, 0) lie strictly inside A's top edge and inside the union boundary of B, C.
    add(px[1], {z0, py[2], zt, py[1]}, 1, 2);
  }
};

TEST(Conform, HomogeneousPointOfThreePlanesIsTheirIntersection) {
  PlaneTable t;
  test::Lcg rnd{777};
  for (int trial = 0; trial < 100; ++trial) {
    K::Plane_3 pl[3];
    for (auto& p : pl) p = K::Plane_3(rnd(), rnd(), rnd(), rnd());
    const auto x = CGAL::intersection(pl[0], pl[1], pl[2]);
    const K::Point_3* v = x ? boost::get<K::Point_3>(&*x) : nullptr;
    ASSERT_NE(v, nullptr);
    const auto h = homogeneous_point({t.intern(pl[0]).id, t.intern(pl[1]).id, t.intern(pl[2]).id}, t);
    ASSERT_NE(sgn(h[3]), 0);
    auto ratio = [&](int i) {
      mpq_class q(h[std::size_t(i)], h[3]);
      q.canonicalize();
      return FT(q);
    };
    EXPECT_TRUE(K::Point_3(ratio(0), ratio(1), ratio(2)) == *v) << "trial " << trial;
  }
  // Dependent planes: w = 0.
  PlaneTable u;
  const int a = u.intern(K::Plane_3(1, 0, 0, -1)).id, b = u.intern(K::Plane_3(0, 1, 0, 0)).id,
            c = u.intern(K::Plane_3(1, 1, 0, 0.5)).id;
  EXPECT_EQ(sgn(homogeneous_point({a, b, c}, u)[3]), 0);
}

TEST(Conform, TJunctionsAreInsertedAndTheExactAreasKept) {
  Scene s;
  for (int threads : {1, 2}) {
    const ExactMesh m = conform_exact(s.regions, s.t, threads, Progress{});
    // 4 corners of A, 2 more of the union of B and C, 4 of D: all distinct exact points.
    ASSERT_EQ(m.points.size(), 10u);
    std::set<K::Point_3> distinct(m.points.begin(), m.points.end());
    EXPECT_EQ(distinct.size(), 10u);
    // The doubles handed to the rounding are CGAL::to_double of the exact coordinates.
    ASSERT_EQ(m.doubles.size(), m.points.size());
    for (std::size_t i = 0; i < m.points.size(); ++i) {
      const auto& e = CGAL::exact(m.points[i]);
      for (int k = 0; k < 3; ++k) EXPECT_EQ(m.doubles[i][std::size_t(k)], CGAL::to_double(e[k])) << i;
    }
    const K::Point_3 t1(s.x[1], s.y[1], 0), t2(s.x[1], s.y[2], 0);
    ASSERT_EQ(m.groups.size(), 3u);
    for (const ExactGroup& g : m.groups) {
      // Counter-clockwise around the plane's normal; the exact area of the group's union.
      FT area2 = 0;
      std::set<K::Point_3> used;
      for (const auto& tri : g.tris) {
        const K::Point_3 &a = m.points[std::size_t(tri[0])], &b = m.points[std::size_t(tri[1])],
                         &c = m.points[std::size_t(tri[2])];
        const FT a2 = signed_area2(a, b, c, g.plane);
        EXPECT_GT(a2, 0);
        area2 += a2;
        used.insert({a, b, c});
      }
      // The exact rectangle: area2 = 2 * area * |n| for the (integer, not unit) normal n.
      const bool is_a = g.front == 1, is_bc = g.back == 0 && g.front == 2;
      const FT w = is_a || is_bc ? FT(s.x[2]) - FT(s.x[0]) : FT(s.y[2]) - FT(s.y[1]);
      const FT h = is_a ? FT(s.y[1]) - FT(s.y[0]) : is_bc ? FT(s.y[2]) - FT(s.y[1]) : FT(s.z1);
      EXPECT_EQ(area2 * area2, 4 * (w * h) * (w * h) * g.plane.orthogonal_vector().squared_length());
      if (is_a) {
        // A: a pentagon with the T-junction (x1, y1, 0) on its top edge: 3 triangles.
        EXPECT_EQ(g.tris.size(), 3u);
        EXPECT_EQ(used.count(t1), 1u);
      } else if (is_bc) {
        // B and C: a hexagon (both wall corners inserted): 4 triangles.
        EXPECT_EQ(g.tris.size(), 4u);
        EXPECT_EQ(used.count(t1) + used.count(t2), 2u);
      } else {
        EXPECT_EQ(g.tris.size(), 2u);
      }
    }
  }
}

}  // namespace
}  // namespace xsect::core::internal
