// The diagram's insertion order (internal/insertion_order.h): the bisection of a sweep,
// and the same label partition whatever the order (build_diagram breaks ties by index).
#include <gtest/gtest.h>

#include <algorithm>
#include <map>
#include <numeric>
#include <set>
#include <string>
#include <tuple>

#include "internal/diagram_build.h"
#include "internal/diagram_reconstruct.h"
#include "internal/insertion_order.h"
#include "internal/label_cells.h"
#include "internal/pieces.h"
#include "internal/polyhedron_convex.h"
#include "xsect/core/reconstruct.h"
#include "xsect/eval/sphere_phantom.h"
#include "xsect/eval/validate_output.h"

namespace xsect::core::internal {
namespace {

sections::SectionSet phantom(eval::PlaneFamily f, int count, int segments) {
  eval::SpherePhantomOptions po;
  po.planes = f;
  po.count = count;
  po.segments = segments;
  return eval::make_sphere_phantom_sections(eval::default_sphere_phantom(), po);
}

TEST(InsertionOrder, BisectsAParallelStackGivenInAnyOrder) {
  const sections::SectionSet s0 = phantom(eval::PlaneFamily::parallel, 7, 16);
  ASSERT_EQ(s0.sections.size(), 7u);
  // The stack's position of each section (its planes are z = const, in stack order).
  const std::vector<int> perm = {4, 0, 6, 2, 5, 1, 3};  // input slot k holds stack section perm[k]
  sections::SectionSet s = s0;
  for (std::size_t k = 0; k < perm.size(); ++k) s.sections[k] = s0.sections[std::size_t(perm[k])];
  for (std::size_t k = 1; k < s0.sections.size(); ++k)
    ASSERT_LT(s0.sections[k - 1].origin.z, s0.sections[k].origin.z) << "the phantom's stack is not in z order";
  const FrontPieces fp = build_pieces(s, resolve_box(s), {});
  const std::vector<int> order = section_insertion_order(fp.pieces, fp.images);
  ASSERT_EQ(order.size(), 7u);
  std::vector<int> pos;  // stack positions in insertion order
  for (int k : order) pos.push_back(perm[std::size_t(k)]);
  // Median first, then the medians of both halves, then the rest (either direction).
  EXPECT_EQ(pos[0], 3);
  EXPECT_EQ(std::set<int>(pos.begin() + 1, pos.begin() + 3), (std::set<int>{1, 5}));
  EXPECT_EQ(std::set<int>(pos.begin() + 3, pos.end()), (std::set<int>{0, 2, 4, 6}));
}

TEST(InsertionOrder, KeepsTheInputOrderWithoutImagesAndListsEverySectionOnce) {
  const sections::SectionSet s = phantom(eval::PlaneFamily::oblique, 6, 12);
  FrontPieces fp = build_pieces(s, resolve_box(s), {});
  std::vector<int> order = section_insertion_order(fp.pieces, fp.images);
  std::vector<int> sorted = order;
  std::sort(sorted.begin(), sorted.end());
  std::vector<int> all(s.sections.size());
  std::iota(all.begin(), all.end(), 0);
  EXPECT_EQ(sorted, all);
  fp.images.clear();  // hand-made pieces: no geometry to order by
  EXPECT_EQ(section_insertion_order(fp.pieces, fp.images), all);
}

/// The output triangles as a sorted list: each (its vertices from the lowest, labels).
std::vector<std::tuple<Point3, Point3, Point3, int, int>> triangle_set(const meshing::InterfaceMesh& m) {
  std::vector<std::tuple<Point3, Point3, Point3, int, int>> out;
  auto less = [](const Point3& a, const Point3& b) { return std::tie(a.x, a.y, a.z) < std::tie(b.x, b.y, b.z); };
  for (std::size_t t = 0; t < m.triangles.size(); ++t) {
    std::array<Point3, 3> p = {m.vertices[std::size_t(m.triangles[t][0])], m.vertices[std::size_t(m.triangles[t][1])],
                               m.vertices[std::size_t(m.triangles[t][2])]};
    while (less(p[1], p[0]) || less(p[2], p[0])) std::rotate(p.begin(), p.begin() + 1, p.end());
    out.emplace_back(p[0], p[1], p[2], m.label_front[t], m.label_back[t]);
  }
  std::sort(out.begin(), out.end(), [&](const auto& a, const auto& b) {
    for (int k = 0; k < 3; ++k) {
      const Point3& pa = k == 0 ? std::get<0>(a) : k == 1 ? std::get<1>(a) : std::get<2>(a);
      const Point3& pb = k == 0 ? std::get<0>(b) : k == 1 ? std::get<1>(b) : std::get<2>(b);
      if (less(pa, pb)) return true;
      if (less(pb, pa)) return false;
    }
    return std::tie(std::get<3>(a), std::get<4>(a)) < std::tie(std::get<3>(b), std::get<4>(b));
  });
  return out;
}

using TriangleSet = std::vector<std::tuple<Point3, Point3, Point3, int, int>>;

/// Validates `r` against the sections `s` with the box `box` (closed, oriented, no
/// self-intersection or overlap, contours interpolated), and checks its triangles equal
/// `reference` (which the first call fills).
void expect_valid_and_same(const Reconstruction& r, const sections::SectionSet& s, const Box3& box,
                           TriangleSet& reference, const std::string& what) {
  sections::SectionSet used = s;
  used.box = box;
  const eval::ValidationResult v = eval::validate_interface_mesh(r.interfaces, &used);
  for (const auto& i : v.issues) ADD_FAILURE() << what << ": " << i.check << ": " << i.message;
  TriangleSet t = triangle_set(r.interfaces);
  if (reference.empty()) {
    reference = std::move(t);
    EXPECT_FALSE(reference.empty()) << what;
  } else {
    EXPECT_EQ(t.size(), reference.size()) << what;
    EXPECT_TRUE(t == reference) << what;
  }
}

TEST(InsertionOrder, AnyOrderGivesTheSameMeshOfPartialFanFrames) {
  // Partial frames: exterior pieces of many distinct times, where the order matters most.
  const sections::SectionSet s = phantom(eval::PlaneFamily::fan, 5, 12);
  const ResolvedBox box = resolve_box(s);
  const FrontPieces fp = build_pieces(s, box, {});
  const std::vector<int> geometric = section_insertion_order(fp.pieces, fp.images);
  std::vector<int> input(s.sections.size());
  std::iota(input.begin(), input.end(), 0);
  ASSERT_NE(geometric, input);
  const std::vector<int> reversed(input.rbegin(), input.rend());
  ReconstructOptions opt;
  opt.threads = 2;
  TriangleSet reference;
  std::vector<std::size_t> cells;
  for (const auto& order : {input, geometric, reversed}) {
    Reconstruction r;
    reconstruct_from_pieces(fp.pieces, fp.images, box.box, opt, {}, r, nullptr, order);
    cells.push_back(r.stats.diagram_cells);
    expect_valid_and_same(r, s, box.box, reference, "order starting " + std::to_string(order[0]));
  }
  ASSERT_FALSE(reference.empty());
  // The order changes the cells (how each owner's region is cut), not the mesh.
  EXPECT_LT(cells[1], cells[0]);
  std::printf("[ measured ] fan 5 frames: diagram cells input order %zu, geometric %zu, reversed %zu\n",
              cells[0], cells[1], cells[2]);
}

// The parallel insertion lists each block's new owners with a thread-local stamp table that
// outlives the diagram. Found in review (2026-12-14): the stamps were insertion x (blocks +
// 1) + block, restarting per diagram, so after the dead cells were compacted (fewer blocks)
// a stamp could repeat the one an owner was last listed with, skipping its difference plane
// (left stale). Stamps are unique in the process now. This test does not reproduce that
// repeat (it needs an exact coincidence); it checks what it would break: the same scene
// reconstructed again in one process, with 2 threads (the parallel path: several blocks of
// 1,024 cells) and with 1 (the one-pass loop, no stamps), gives one valid mesh.
TEST(InsertionOrder, RepeatedParallelReconstructionsInOneProcessGiveTheSameMesh) {
  const sections::SectionSet s = phantom(eval::PlaneFamily::oblique, 12, 12);
  TriangleSet reference;
  for (int threads : {1, 2, 2, 2}) {
    ReconstructOptions opt;
    opt.threads = threads;
    const Reconstruction r = reconstruct(s, opt);
    ASSERT_GT(r.stats.diagram_cells, 2 * 1024u) << "too few cells for several blocks";
    expect_valid_and_same(r, s, r.box.box, reference, std::to_string(threads) + " threads");
  }
}

}  // namespace
}  // namespace xsect::core::internal
