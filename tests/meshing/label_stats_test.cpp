// tests for xsect/meshing/label_stats.h
#include "xsect/meshing/label_stats.h"

#include <gtest/gtest.h>

#include "io/test_meshes.h"

using namespace xsect;
using namespace xsect::meshing;

TEST(LabelStats, UnitCubeHasAreaSixVolumeOneAndOneComponent) {
  const LabelStats st = label_stats(extract_label_surface(testmesh::unit_cube(3), 3));
  EXPECT_EQ(st.label, 3);
  EXPECT_EQ(st.vertices, 8u);
  EXPECT_EQ(st.triangles, 12u);
  EXPECT_DOUBLE_EQ(st.area_mm2, 6.0);
  EXPECT_DOUBLE_EQ(st.volume_mm3, 1.0);
  EXPECT_EQ(st.components, 1u);
}

TEST(LabelStats, CavityCountsAsSecondComponentAndSubtractsItsVolume) {
  const InterfaceMesh m = testmesh::cube_with_cavity();
  const LabelStats outer = label_stats(extract_label_surface(m, 1));
  EXPECT_DOUBLE_EQ(outer.volume_mm3, 26.0);
  EXPECT_DOUBLE_EQ(outer.area_mm2, 54.0 + 6.0);
  EXPECT_EQ(outer.components, 2u);
  const LabelStats inner = label_stats(extract_label_surface(m, 2));
  EXPECT_DOUBLE_EQ(inner.volume_mm3, 1.0);
  EXPECT_EQ(inner.components, 1u);
}

TEST(LabelStats, InvertedSurfaceHasNegativeVolume) {
  LabelSurface s = extract_label_surface(testmesh::unit_cube(), 1);
  for (auto& t : s.triangles) std::swap(t[1], t[2]);
  EXPECT_DOUBLE_EQ(label_stats(s).volume_mm3, -1.0);
}

TEST(LabelStats, CubesTouchingAlongAnEdgeAreOneComponentButApartAreTwo) {
  testmesh::Builder touching;
  touching.box({0, 0, 0}, {1, 1, 1}, 1, 0);
  touching.box({1, 1, 0}, {2, 2, 1}, 1, 0);
  const LabelStats a = label_stats(extract_label_surface(touching.m, 1));
  EXPECT_EQ(a.components, 1u);
  EXPECT_DOUBLE_EQ(a.volume_mm3, 2.0);
  testmesh::Builder apart;
  apart.box({0, 0, 0}, {1, 1, 1}, 1, 0);
  apart.box({2, 2, 0}, {3, 3, 1}, 1, 0);
  EXPECT_EQ(label_stats(extract_label_surface(apart.m, 1)).components, 2u);
}
