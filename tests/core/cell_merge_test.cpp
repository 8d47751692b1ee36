// White-box tests of cell merging (internal/cell_merge.h): the exact convexity test of a
// union, the merged polyhedron's invariants and volume, and merge_cells on small complexes.
#include <gtest/gtest.h>

#include "internal/cell_merge.h"
#include "internal/polyhedron_convex.h"

namespace xsect::core::internal {
namespace {

const Box3 kCube{{-1, -1, -1}, {1, 1, 1}};

/// Index of the face of `p` on the plane of `h` (any orientation), or -1.
int face_on(const ConvexPolyhedron& p, OrientedPlane h) {
  for (std::size_t f = 0; f < p.faces.size(); ++f)
    if (p.faces[f].plane.id == h.id) return int(f);
  return -1;
}

ConvexPolyhedron clipped(ConvexPolyhedron p, std::initializer_list<OrientedPlane> hs, const PlaneTable& t) {
  for (const OrientedPlane& h : hs) {
    ClipResult r = clip(p, h, t);
    EXPECT_TRUE(r.inside.has_value());
    p = std::move(*r.inside);
  }
  return p;
}

OrientedPlane opposite(OrientedPlane h) { return {h.id, !h.flip}; }

TEST(CellMerge, TwoHalvesOfTheBoxMergeIntoTheBox) {
  PlaneTable t;
  const ConvexPolyhedron box = make_box_polyhedron(kCube, t);
  const OrientedPlane x0 = t.intern(K::Plane_3(1, 0, 0, 0));  // x <= 0
  ClipResult r = clip(box, x0, t);
  ASSERT_TRUE(r.split());
  const ConvexPolyhedron &a = *r.inside, &b = *r.outside;
  const int fa = face_on(a, x0), fb = face_on(b, x0);
  ASSERT_GE(fa, 0);
  ASSERT_GE(fb, 0);
  EXPECT_TRUE(union_is_convex(a, fa, b, fb, t));
  EXPECT_TRUE(union_is_convex(b, fb, a, fa, t));
  const ConvexPolyhedron m = merge_union(a, fa, b, fb, box, t);
  EXPECT_TRUE(is_valid(m, t));
  EXPECT_EQ(volume(m), FT(8));
  EXPECT_EQ(m.vertices.size(), 8u);  // the points on x = 0 are no vertices of the union
  EXPECT_EQ(m.faces.size(), 6u);
}

TEST(CellMerge, ARidgeAcrossTheCommonFaceMergesAValleyDoesNot) {
  PlaneTable t;
  const ConvexPolyhedron box = make_box_polyhedron(kCube, t);
  const OrientedPlane xneg = t.intern(K::Plane_3(1, 0, 0, 0));  // x <= 0
  const OrientedPlane xpos = opposite(xneg);                     // x >= 0
  // Roof planes 4z - x - 2 <= 0 (z <= 1/2 + x/4) and 4z + x - 2 <= 0 (z <= 1/2 - x/4).
  const OrientedPlane up = t.intern(K::Plane_3(-1, 0, 4, -2)), down = t.intern(K::Plane_3(1, 0, 4, -2));
  // Ridge: z <= 1/2 - |x|/4 is convex; the common face on x = 0 is the same rectangle, but
  // its top edge lies on different planes in the two cells (a crease).
  const ConvexPolyhedron a = clipped(box, {xneg, up}, t), b = clipped(box, {xpos, down}, t);
  const int fa = face_on(a, xneg), fb = face_on(b, xneg);
  ASSERT_TRUE(union_is_convex(a, fa, b, fb, t));
  const ConvexPolyhedron m = merge_union(a, fa, b, fb, box, t);
  EXPECT_TRUE(is_valid(m, t));
  EXPECT_EQ(volume(m), volume(a) + volume(b));
  EXPECT_EQ(volume(m), FT(8) - FT(5) / 2);  // the box minus the roof: 2 * (1 + 1/4) cut away
  // Valley: z <= 1/2 + |x|/4 is not convex.
  const ConvexPolyhedron c = clipped(box, {xneg, down}, t), e = clipped(box, {xpos, up}, t);
  EXPECT_FALSE(union_is_convex(c, face_on(c, xneg), e, face_on(e, xneg), t));
}

TEST(CellMerge, DifferentCommonFacesDoNotMerge) {
  PlaneTable t;
  const ConvexPolyhedron box = make_box_polyhedron(kCube, t);
  const OrientedPlane xneg = t.intern(K::Plane_3(1, 0, 0, 0));
  const OrientedPlane yneg = t.intern(K::Plane_3(0, 1, 0, 0));
  // a = half box, b = a quarter: the union is an L, the faces on x = 0 differ.
  const ConvexPolyhedron a = clipped(box, {xneg}, t), b = clipped(box, {opposite(xneg), yneg}, t);
  EXPECT_FALSE(union_is_convex(a, face_on(a, xneg), b, face_on(b, xneg), t));
  EXPECT_FALSE(union_is_convex(b, face_on(b, xneg), a, face_on(a, xneg), t));
  // A slanted cut x + y <= 1 of the other half only, through its edge x = 0, y = 1: a ∪ b2
  // is convex (the box cut by x + y <= 1). The common faces are the same square, but its
  // edge y = 1 lies on y = 1 in a and on the slant plane in b2 (exact vertex tests decide).
  const OrientedPlane slant = t.intern(K::Plane_3(1, 1, 0, -1));  // x + y <= 1
  const ConvexPolyhedron b2 = clipped(box, {opposite(xneg), slant}, t);
  ASSERT_TRUE(union_is_convex(a, face_on(a, xneg), b2, face_on(b2, xneg), t));
  const ConvexPolyhedron m = merge_union(a, face_on(a, xneg), b2, face_on(b2, xneg), box, t);
  EXPECT_TRUE(is_valid(m, t));
  EXPECT_EQ(volume(m), FT(8) - FT(1));
}

TEST(CellMerge, MergeCellsJoinsOnlyEqualOwnersAndLabels) {
  PlaneTable t;
  const ConvexPolyhedron box = make_box_polyhedron(kCube, t);
  const OrientedPlane xneg = t.intern(K::Plane_3(1, 0, 0, 0));
  const OrientedPlane yneg = t.intern(K::Plane_3(0, 1, 0, 0));
  const OrientedPlane zneg = t.intern(K::Plane_3(0, 0, 1, 0));
  // The eight octants.
  std::vector<DiagramCell> cells;
  for (int i = 0; i < 8; ++i) {
    const OrientedPlane hx = i & 1 ? opposite(xneg) : xneg, hy = i & 2 ? opposite(yneg) : yneg,
                        hz = i & 4 ? opposite(zneg) : zneg;
    cells.push_back({clipped(box, {hx, hy, hz}, t), 7, 3, -1, {}, false});
  }
  std::vector<DiagramCell> all = cells;
  MergeStats st = merge_cells(all, box, t, 1);
  ASSERT_EQ(all.size(), 1u);
  EXPECT_EQ(st.merges, 7u);
  EXPECT_TRUE(is_valid(all[0].poly, t));
  EXPECT_EQ(volume(all[0].poly), FT(8));
  EXPECT_EQ(all[0].owner, 7);
  EXPECT_EQ(all[0].label, 3);
  // Owner 8 on z >= 0, and label 4 on y >= 0 there: three cells (z < 0; z > 0 by y).
  std::vector<DiagramCell> mixed = cells;
  for (int i = 4; i < 8; ++i) mixed[std::size_t(i)].owner = 8;
  for (int i : {6, 7}) mixed[std::size_t(i)].label = 4;
  merge_cells(mixed, box, t, 2);
  ASSERT_EQ(mixed.size(), 3u);
  FT total = 0;
  for (const auto& c : mixed) {
    EXPECT_TRUE(is_valid(c.poly, t));
    total += volume(c.poly);
    EXPECT_EQ(volume(c.poly), c.owner == 7 ? FT(4) : FT(2));
  }
  EXPECT_EQ(total, FT(8));
  // Nothing left to merge: a second call changes nothing.
  EXPECT_EQ(merge_cells(mixed, box, t, 1).merges, 0u);
  EXPECT_EQ(mixed.size(), 3u);
}

}  // namespace
}  // namespace xsect::core::internal
