// tests for xsect/meshing/contour_tolerance.h: the coverage walk shared by the validator and
// the rounding's repair.
#include "xsect/meshing/contour_tolerance.h"

#include <gtest/gtest.h>

#include <map>
#include <set>

using namespace xsect;
using namespace xsect::meshing;

namespace {

struct Graph {
  std::vector<Point3> p;
  std::map<std::int32_t, std::set<std::int32_t>> adj;
  void edge(std::int32_t a, std::int32_t b) {
    adj[a].insert(b);
    adj[b].insert(a);
  }
  ContourWalk walk(const Point3& P, const Point3& Q, double tol, std::vector<std::int32_t> starts,
                   std::int32_t end) const {
    return walk_contour_edge(
        P, Q, tol, std::move(starts), end, [&](std::int32_t v) { return p[std::size_t(v)]; },
        [&](std::int32_t v, std::vector<std::int32_t>& out) {
          const auto it = adj.find(v);
          if (it != adj.end()) out.insert(out.end(), it->second.begin(), it->second.end());
        });
  }
};

}  // namespace

TEST(ContourWalk, FollowsMeshEdgesAlongTheSegment) {
  Graph g;
  g.p = {{0, 0, 0}, {0.5, 0, 0}, {1, 0, 0}, {0.5, 1, 0}};
  g.edge(0, 1);
  g.edge(1, 2);
  g.edge(0, 3);
  g.edge(3, 2);
  EXPECT_TRUE(g.walk({0, 0, 0}, {1, 0, 0}, 1e-9, {0}, 2).covered);
}

TEST(ContourWalk, AnEdgeOffTheSegmentDoesNotCover) {
  Graph g;
  g.p = {{0, 0, 0}, {1, 0, 0}, {0.5, 1, 0}};
  g.edge(0, 2);
  g.edge(2, 1);
  const ContourWalk w = g.walk({0, 0, 0}, {1, 0, 0}, 1e-9, {0}, 1);
  EXPECT_FALSE(w.covered);
  EXPECT_EQ(w.reached, 0.0);
}

// A contour edge shorter than the output precision (an input polygon with two vertices 1e-14
// apart: the four-sphere phantom on orthogonal planes with 9 or 13 segments, where two circle
// polygons cross next to a third's vertex). Both of its mesh vertices lie within tol of P, so
// both are starts; the walk put them in `seen` first and never took the mesh edge between
// them ("not covered (covered up to t = 0)" on a valid mesh).
TEST(ContourWalk, AnEdgeShorterThanTheToleranceIsCoveredByTheMeshEdgeBetweenItsEnds) {
  Graph g;
  const Point3 P{7.254030476052604, -20, 28.966723144453585}, Q{7.2540304760526126, -20, 28.966723144453578};
  g.p = {P, Q, {8, -21, 28.9}};
  g.edge(0, 1);
  g.edge(1, 2);
  g.edge(2, 0);
  EXPECT_TRUE(g.walk(P, Q, 1e-7, {0, 1}, 1).covered);
  // Without the mesh edge between the two ends it is not covered (only a detour through a
  // vertex off the segment).
  Graph h;
  h.p = g.p;
  h.edge(1, 2);
  h.edge(2, 0);
  EXPECT_FALSE(h.walk(P, Q, 1e-7, {0, 1}, 1).covered);
}
