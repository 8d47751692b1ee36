// resolve_box (DESIGN §2 box rule), against numbers computed by hand.
#include <gtest/gtest.h>

#include <cmath>

#include "xsect/common/errors.h"
#include "xsect/core/reconstruct.h"

namespace xsect::core {
namespace {

sections::Section square_at(const Point3& o, const Vector3& u, const Vector3& v, double r) {
  sections::Section s;
  s.id = "s";
  s.origin = o;
  s.u = u;
  s.v = v;
  s.regions.push_back({1, {{{-r, -r}, {r, -r}, {r, r}, {-r, r}}, {}}});
  return s;
}

sections::SectionSet z_stack(std::initializer_list<double> zs) {
  sections::SectionSet set;
  for (double z : zs) set.sections.push_back(square_at({5, 5, z}, {1, 0, 0}, {0, 1, 0}, 5));
  return set;
}

TEST(ResolveBox, ParallelStackUsesMedianSpacingAsMargin) {
  // Planes z = 0, 10, 30; squares [0,10]^2. Nearest other planes: 10, 10, 20 -> d = 10.
  // Diagonal of [0,10]x[0,10]x[0,30] = sqrt(1100) = 33.17; 5% = 1.66 < 10.
  const ResolvedBox r = resolve_box(z_stack({0, 10, 30}));
  EXPECT_FALSE(r.from_input);
  EXPECT_DOUBLE_EQ(r.spacing_mm, 10);
  EXPECT_DOUBLE_EQ(r.margin_mm, 10);
  EXPECT_DOUBLE_EQ(r.box.min.x, -10);
  EXPECT_DOUBLE_EQ(r.box.min.y, -10);
  EXPECT_DOUBLE_EQ(r.box.min.z, -10);
  EXPECT_DOUBLE_EQ(r.box.max.x, 20);
  EXPECT_DOUBLE_EQ(r.box.max.y, 20);
  EXPECT_DOUBLE_EQ(r.box.max.z, 40);
}

TEST(ResolveBox, EvenCountTakesTheMeanOfTheTwoMiddleSpacings) {
  // z = 0, 1, 3, 7: nearest distances 1, 1, 2, 4 -> median (1 + 2) / 2 = 1.5.
  const ResolvedBox r = resolve_box(z_stack({0, 1, 3, 7}));
  EXPECT_DOUBLE_EQ(r.spacing_mm, 1.5);
  // Diagonal of [0,10]^2 x [0,7] = sqrt(249) = 15.78; 5% = 0.789 < 1.5.
  EXPECT_DOUBLE_EQ(r.margin_mm, 1.5);
}

TEST(ResolveBox, PlanesThroughTheCentroidDoNotCountAndTheFivePercentFloorApplies) {
  // Three orthogonal planes through the origin, squares [-1,1]^2: every other plane passes
  // exactly through each centroid -> d undefined; margin = 5% of 2*sqrt(3).
  sections::SectionSet set;
  set.sections.push_back(square_at({0, 0, 0}, {1, 0, 0}, {0, 1, 0}, 1));
  set.sections.push_back(square_at({0, 0, 0}, {1, 0, 0}, {0, 0, 1}, 1));
  set.sections.push_back(square_at({0, 0, 0}, {0, 1, 0}, {0, 0, 1}, 1));
  const ResolvedBox r = resolve_box(set);
  EXPECT_EQ(r.spacing_mm, 0);
  EXPECT_NEAR(r.margin_mm, 0.05 * 2 * std::sqrt(3.0), 1e-15);
  EXPECT_NEAR(r.box.max.z, 1 + 0.05 * 2 * std::sqrt(3.0), 1e-15);
}

TEST(ResolveBox, PlanesCuttingASectionsDataDoNotCountEvenOffItsCentroid) {
  // Three orthogonal disks through one centre, one rounded so that the other planes miss its
  // vertex centroid by ~1e-16: they still cut its data, so d stays undefined (was 5e-16).
  sections::SectionSet set;
  set.sections.push_back(square_at({0, 0, 0}, {1, 0, 0}, {0, 1, 0}, 1));
  set.sections.push_back(square_at({0, 0, 0}, {1, 0, 0}, {0, 0, 1}, 1));
  auto off = square_at({0, 0, 0}, {0, 1, 0}, {0, 0, 1}, 1);
  off.regions[0].shape.outer[0].x = std::nextafter(-1.0, 0.0);  // centroid off by ~3e-17
  set.sections.push_back(off);
  const ResolvedBox r = resolve_box(set);
  EXPECT_EQ(r.spacing_mm, 0);
}

TEST(ResolveBox, CoplanarSectionsAreNotEachOthersNeighbours) {
  // Two sections on z = 0 and one on z = 4: the coplanar pair ignore each other.
  sections::SectionSet set = z_stack({0, 0, 4});
  const ResolvedBox r = resolve_box(set);
  EXPECT_DOUBLE_EQ(r.spacing_mm, 4);
}

TEST(ResolveBox, InputBoxWinsAndMarginOptionOverrides) {
  sections::SectionSet set = z_stack({0, 10, 30});
  ReconstructOptions opt;
  opt.margin_mm = 2;
  const ResolvedBox m = resolve_box(set, opt);
  EXPECT_DOUBLE_EQ(m.margin_mm, 2);
  EXPECT_DOUBLE_EQ(m.box.min.z, -2);
  EXPECT_DOUBLE_EQ(m.box.max.x, 12);
  set.box = Box3{{-1, -2, -3}, {4, 5, 6}};
  const ResolvedBox b = resolve_box(set, opt);
  EXPECT_TRUE(b.from_input);
  EXPECT_EQ(b.margin_mm, 0);
  EXPECT_EQ(b.box.min.y, -2);
  EXPECT_EQ(b.box.max.z, 6);
}

TEST(ResolveBox, RejectsNoDataNegativeMarginAndEmptyInputBox) {
  sections::SectionSet empty;
  EXPECT_THROW(resolve_box(empty), InputError);
  sections::SectionSet set = z_stack({0, 10});
  ReconstructOptions opt;
  opt.margin_mm = -1;
  EXPECT_THROW(resolve_box(set, opt), InputError);
  set.box = Box3{{0, 0, 0}, {1, 0, 1}};
  EXPECT_THROW(resolve_box(set), InputError);
}

}  // namespace
}  // namespace xsect::core
