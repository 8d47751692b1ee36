// split_label_cells (internal/label_cells.h) on hand-made one-cell diagrams: every part it
// leaves must carry the label of the extended image at the part's points, whichever way
// the split is decided (candidates of one label, a candidate holding the cell, the
// surviving candidates' label, clipping).
#include <gtest/gtest.h>

#include "internal/diagram_build.h"
#include "internal/label_cells.h"
#include "internal/pieces.h"
#include "internal/polyhedron_convex.h"
#include "xsect/core/reconstruct.h"
#include "xsect/sections/validate.h"

namespace xsect::core::internal {
namespace {

TEST(LabelCells, EveryPartOfEveryCellCarriesTheImageLabelAtItsPoints) {
  // One full section z = 0 with a triangle of label 1: the label-0 polygons along its
  // hypotenuse have (s, t) boxes reaching into the triangle, so cells inside it near that
  // edge have candidates of two labels and are decided by containment.
  sections::SectionSet s;
  s.labels = {{1, "one", {1, 0, 0}}};
  s.box = Box3{{-1, -1, -1}, {1, 1, 1}};
  sections::Section sec;
  sec.id = "z0";
  sec.origin = {0, 0, 0};
  sec.u = {1, 0, 0};
  sec.v = {0, 1, 0};
  sec.regions.push_back({1, {Ring2{{-0.8, -0.8}, {0.8, -0.8}, {-0.8, 0.8}}, {}}});
  s.sections.push_back(sec);
  sections::validate_sections(s, "test");
  const FrontPieces fp = build_pieces(s, resolve_box(s), {});
  ASSERT_EQ(fp.images.size(), 1u);
  const ExtendedImage& im = fp.images[0];
  ASSERT_FALSE(im.empty());
  int owner = -1;
  for (std::size_t i = 0; i < fp.pieces.size() && owner < 0; ++i)
    if (fp.pieces[i].section == 0) owner = int(i);
  ASSERT_GE(owner, 0);

  constexpr int kN = 12;  // a kN x kN grid of small boxes above the section plane
  int mixed_candidates_one_cell = 0, split = 0;
  for (int i = 0; i < kN; ++i)
    for (int j = 0; j < kN; ++j) {
      const double x0 = -0.95 + 1.9 * i / kN, y0 = -0.95 + 1.9 * j / kN, w = 0.6 / kN;
      Diagram d;
      const ConvexPolyhedron cube = make_box_polyhedron(Box3{{x0, y0, 0.1}, {x0 + w, y0 + w, 0.2}}, d.planes);
      std::vector<int> cand;
      const bool mixed = uniform_image_label(cube, im, &cand) < 0 && cand.size() > 1;
      d.cells.push_back({cube, owner, /*label=*/99, /*uniform=*/-1, {}, false});
      split_label_cells(d, fp.pieces, fp.images, 1);
      ASSERT_FALSE(d.cells.empty());
      if (mixed && d.cells.size() == 1) ++mixed_candidates_one_cell;
      if (d.cells.size() > 1) ++split;
      for (const DiagramCell& c : d.cells) {
        // The vertex average of a convex part is inside it, so inside one image polygon.
        double m[3] = {0, 0, 0};
        for (const auto& v : c.poly.vertices) {
          m[0] += CGAL::to_double(v.x()) / double(c.poly.vertices.size());
          m[1] += CGAL::to_double(v.y()) / double(c.poly.vertices.size());
          m[2] += CGAL::to_double(v.z()) / double(c.poly.vertices.size());
        }
        EXPECT_EQ(c.label, im.label_at(K::Point_3(m[0], m[1], m[2])))
            << "box " << i << "," << j << " with " << d.cells.size() << " part(s)";
      }
    }
  // The cases this test is about occurred: cells with candidates of several labels left
  // whole, and cells split.
  EXPECT_GT(mixed_candidates_one_cell, 0);
  EXPECT_GT(split, 0);
}

}  // namespace
}  // namespace xsect::core::internal
