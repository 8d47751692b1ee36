// White-box tests of the rounding of the exact conforming mesh to doubles
// (internal/rounding.h): hand-made exact meshes whose nearest doubles are defective.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <vector>

#include "internal/rounding.h"
#include "xsect/eval/validate_output.h"

namespace xsect::core::internal {
namespace {

/// Adds a planar group of `tris` to m with labels back -> front: the plane through the first
/// triangle, its normal pointing away from `behind` (a point on the back label's side), the
/// triangles counter-clockwise around it.
void add_group(ExactMesh& m, std::vector<std::array<int, 3>> tris, std::int32_t back, std::int32_t front,
               const K::Point_3& behind) {
  ExactGroup g;
  const auto& p = m.points;
  g.plane = K::Plane_3(p[std::size_t(tris[0][0])], p[std::size_t(tris[0][1])], p[std::size_t(tris[0][2])]);
  if (g.plane.has_on_positive_side(behind)) g.plane = g.plane.opposite();
  g.back = back;
  g.front = front;
  for (auto t : tris) {
    const K::Vector_3 n = CGAL::cross_product(p[std::size_t(t[1])] - p[std::size_t(t[0])],
                                              p[std::size_t(t[2])] - p[std::size_t(t[0])]);
    if (CGAL::is_negative(n * g.plane.orthogonal_vector())) std::swap(t[1], t[2]);
    g.tris.push_back({t[0], t[1], t[2]});
  }
  m.groups.push_back(std::move(g));
}

/// A tetrahedron (label 1 inside, 0 outside) with corners a, b, d on z = 0 and apex e; the
/// bottom face holds an extra exact point c, 1e-20 above the edge ab inside the face. Its
/// nearest double lies on ab, so the sliver (a, b, c) is degenerate on the doubles.
ExactMesh sliver_tetrahedron() {
  const K::Point_3 a(1, 1, 0), b(3, 1, 0), d(2, 3, 0), e(2, 2, 2);
  const K::Point_3 c(2, FT(1) + FT(1) / FT(1e20), 0);
  ExactMesh m;
  m.points = {a, b, c, d, e};
  const K::Point_3 inside(2, 2, 0.5);
  auto face = [&](std::vector<std::array<int, 3>> tris) { add_group(m, std::move(tris), 1, 0, inside); };
  face({{0, 1, 2}, {1, 3, 2}, {3, 0, 2}});  // bottom, split at c
  face({{0, 1, 4}});
  face({{1, 3, 4}});
  face({{3, 0, 4}});
  return m;
}

TEST(Rounding, NearestDoublesOfTheSliverAreDegenerate) {
  const ExactMesh m = sliver_tetrahedron();
  EXPECT_EQ(CGAL::to_double(m.points[2].y()), 1.0);  // c rounds onto the edge ab
  EXPECT_FALSE(CGAL::collinear(m.points[0], m.points[1], m.points[2]));  // exactly it is not
}

TEST(Rounding, VertexOnAnEdgeAfterRoundingIsInsertedIntoIt) {
  RoundingReport rr;
  const meshing::InterfaceMesh out = round_exact_mesh(sliver_tetrahedron(), rr);
  EXPECT_TRUE(rr.defects.empty()) << rr.defects.front();
  EXPECT_GE(rr.repairs, 1u);
  EXPECT_EQ(rr.max_collapse, 0.0);  // repaired by inserting c into ab, nothing moved
  EXPECT_EQ(out.vertices.size(), 5u);
  EXPECT_EQ(out.triangles.size(), 6u);  // sliver gone, the side face (a, b, e) split at c
  const eval::ValidationResult v = eval::validate_interface_mesh(out, nullptr);
  for (const auto& i : v.issues) ADD_FAILURE() << i.check << " " << i.where << ": " << i.message;
}

TEST(Rounding, ARepairWithinTheOutputPrecisionOfAContourEdgeIsAllowed) {
  // The same sliver with ab an input contour edge: inserting c (whose doubles lie on ab)
  // into ab keeps the edge covered at the output precision, so the repair still runs and
  // the output covers ab by a -> c -> b. (Edits that would leave a covered contour edge
  // uncovered are refused: stress seed 44, reconstruct_scenes_test.cpp.)
  ExactMesh m = sliver_tetrahedron();
  m.contour_edges = {{0, 1, 0}};
  m.contour = {1, 1, 0, 0, 0};
  RoundingReport rr;
  const meshing::InterfaceMesh out = round_exact_mesh(m, rr);
  EXPECT_TRUE(rr.defects.empty()) << rr.defects.front();
  EXPECT_GE(rr.repairs, 1u);
  EXPECT_EQ(out.triangles.size(), 6u);
  auto vertex = [&](double x, double y, double z) {
    for (std::size_t i = 0; i < out.vertices.size(); ++i)
      if (out.vertices[i] == Point3{x, y, z}) return int(i);
    return -1;
  };
  const int a = vertex(1, 1, 0), b = vertex(3, 1, 0), c = vertex(2, 1, 0);
  ASSERT_TRUE(a >= 0 && b >= 0 && c >= 0);
  bool ac = false, cb = false;
  for (const auto& t : out.triangles)
    for (int k = 0; k < 3; ++k) {
      const int p = t[std::size_t(k)], q = t[std::size_t((k + 1) % 3)];
      ac = ac || (p == a && q == c) || (p == c && q == a);
      cb = cb || (p == c && q == b) || (p == b && q == c);
    }
  EXPECT_TRUE(ac && cb);
}

TEST(Rounding, ValidExactMeshIsLeftAlone) {
  ExactMesh m = sliver_tetrahedron();
  m.points[2] = K::Point_3(2, 1.5, 0);  // well inside the bottom face
  RoundingReport rr;
  const meshing::InterfaceMesh out = round_exact_mesh(m, rr);
  EXPECT_EQ(rr.repairs, 0u);
  EXPECT_TRUE(rr.defects.empty());
  EXPECT_EQ(out.triangles.size(), 6u);
  EXPECT_TRUE(eval::validate_interface_mesh(out, nullptr).issues.empty());
}

/// A tetrahedron of label 1 in label 0 (bottom a, b, d on z = 1, apex e) whose bottom layer,
/// 1e-20 thick, is label 2: the plane z = 1 + 1e-20 cuts the side edges at a', b', d', whose
/// nearest doubles are a, b, d. On the doubles the layer is flat: its side strips vanish and
/// its top face (a', b', d'), between labels 2 and 1, lies on the bottom face (a, b, d),
/// between 2 and 0. `same_orientation`: the top face's group is oriented from 1 down into 2
/// (so both faces point down, label 2 in front of one and behind the other: the orthogonal
/// phantom with 10 segments), else from 2 up into 1 (both have label 2 behind: 14 segments).
ExactMesh layered_tetrahedron(bool same_orientation) {
  const FT h = FT(1) / FT(1e20), t = h / 2;
  const K::Point_3 a(1, 1, 1), b(3, 1, 1), d(2, 3, 1), e(2, 2, 3);
  const K::Point_3 a2(1 + t, 1 + t, 1 + h), b2(3 - t, 1 + t, 1 + h), d2(2, 3 - t, 1 + h);
  ExactMesh m;
  m.points = {a, b, d, e, a2, b2, d2};
  m.contour = {1, 1, 1, 1, 0, 0, 0};  // a, b, d, e are never collapsed
  const K::Point_3 inside(2, 2, 1.5), above(2, 2, 2), below(2, 2, 0);
  add_group(m, {{0, 1, 2}}, 2, 0, inside);  // bottom, normal down
  if (same_orientation) add_group(m, {{4, 5, 6}}, 1, 2, above);  // top of the layer, normal down
  else add_group(m, {{4, 5, 6}}, 2, 1, below);                   // normal up
  for (auto [p, q, p2, q2] : {std::array<int, 4>{0, 1, 4, 5}, {1, 2, 5, 6}, {2, 0, 6, 4}}) {
    add_group(m, {{p, q, q2}, {p, q2, p2}}, 2, 0, inside);  // the layer's side strip
    add_group(m, {{p2, q2, 3}}, 1, 0, inside);              // the tetrahedron's side above it
  }
  return m;
}

TEST(Rounding, AFlatPocketIsFusedWhateverTheOrientationOfItsTwoFaces) {
  for (bool same : {false, true}) {
    const ExactMesh m = layered_tetrahedron(same);
    EXPECT_EQ(CGAL::to_double(m.points[4].z()), 1.0);  // a' rounds onto a
    RoundingReport rr;
    const meshing::InterfaceMesh out = round_exact_mesh(m, rr);
    EXPECT_TRUE(rr.defects.empty()) << (same ? "same: " : "opposite: ") << rr.defects.front();
    EXPECT_GE(rr.repairs, 1u);
    ASSERT_EQ(out.triangles.size(), 4u) << same;  // the layer is gone: a tetrahedron of label 1
    for (std::size_t i = 0; i < out.triangles.size(); ++i)  // 1 | 0, either way round
      EXPECT_EQ(std::minmax(out.label_back[i], out.label_front[i]), std::minmax(0, 1)) << same;
    const eval::ValidationResult v = eval::validate_interface_mesh(out, nullptr);
    for (const auto& i : v.issues) ADD_FAILURE() << same << ": " << i.check << " " << i.where << ": " << i.message;
  }
}


/// Label 1 below the plane z = x + 1 and label 2 above it, both pyramids over a 10-gon of
/// doubles on the plane (apexes e1 and e2), with a layer of label 0 between them: label 1's
/// top is a fan around c1 on the plane (one group, 1 | 0), label 2's bottom a fan around c2,
/// 1e-20 above the plane (0 | 2). The layer is a flat solid of 20 faces. c2's double
/// (CGAL::to_double of the exact value: truncated, as ExactMesh::doubles says) lies below
/// the plane: its x = 0.5 + 2^-53 is a double, its z = x + 1 + 1e-20 loses 2^-53 + 1e-20 (the
/// ulp at 1.5 is 2^-52), so on the doubles the layer is inside out near c2: no triangle
/// flipped against its own plane, none intersecting, but in front of label 2's bottom labels
/// 1 and 2 overlap (stress seed 2035). The winding rule does not count label 0, so it sees
/// an overlap, not an inverted part. Every vertex but c2 is an input contour vertex. No
/// single edit, cluster collapse or trial (at most 8 repairs after its edit: 10 coincident
/// pairs would need 10 fusions) repairs it.
ExactMesh inverted_background_layer() {
  const FT eps = FT(1) / FT(1e20), x0 = FT(0.5) + FT(std::ldexp(1.0, -53));
  ExactMesh m;
  constexpr int n = 10;  // rim vertices: doubles on the plane, around (0.5, 0.5)
  for (int k = 0; k < n; ++k) {
    // On a grid of 2^-20, so z = x + 1 is a double too.
    const double u = std::ldexp(std::round(std::ldexp(0.5 + 0.75 * std::cos(2 * M_PI * k / n), 20)), -20);
    const double v = std::ldexp(std::round(std::ldexp(0.5 + 0.5 * std::sin(2 * M_PI * k / n), 20)), -20);
    m.points.emplace_back(u, v, u + 1);
  }
  m.points.emplace_back(0.25, 0.5, 1.25);            // c1 = 10, on the plane
  m.points.emplace_back(x0, FT(0.5), x0 + 1 + eps);  // c2 = 11
  m.points.emplace_back(1.2, 0.5, 0.7);              // e1 = 12
  m.points.emplace_back(-0.2, 0.5, 2.3);             // e2 = 13
  m.contour.assign(m.points.size(), 1);
  m.contour[n + 1] = 0;  // c2 may vanish
  const K::Point_3 in1(0.71, 0.5, 1.26), in2(0.29, 0.5, 1.74);
  std::vector<std::array<int, 3>> top, bottom;
  for (int k = 0; k < n; ++k) {
    const int u = k, w = (k + 1) % n;
    top.push_back({u, w, n});
    bottom.push_back({u, w, n + 1});
  }
  add_group(m, top, 1, 0, in1);     // label 1's top: a fan around c1 (one plane)
  for (auto t : bottom) add_group(m, {t}, 0, 2, in1);  // label 2's bottom: a fan around c2
  for (int k = 0; k < n; ++k) {
    const int u = k, w = (k + 1) % n;
    add_group(m, {{u, w, n + 2}}, 1, 0, in1);  // label 1's sides
    add_group(m, {{u, w, n + 3}}, 2, 0, in2);  // label 2's sides
  }
  return m;
}

TEST(Rounding, AnInvertedLayerOfTheBackgroundBetweenTwoLabelsIsHandedToOneOfThem) {
  const ExactMesh m = inverted_background_layer();
  // Exactly c2 is above the plane z = x + 1 (by 1e-20 in z); its doubles are below it.
  EXPECT_GT(m.points[11].z() - m.points[11].x() - 1, 0);
  const double cx = CGAL::to_double(m.points[11].x().exact()), cz = CGAL::to_double(m.points[11].z().exact());
  EXPECT_LT(FT(cz) - FT(cx) - 1, 0);
  RoundingReport rr;
  const meshing::InterfaceMesh out = round_exact_mesh(m, rr);
  EXPECT_TRUE(rr.defects.empty()) << rr.defects.front();
  EXPECT_EQ(rr.repairs, 1u);
  // Handing the layer to label 1 (tried first: the lower label) would take label 1's top
  // away and with it the contour vertex c1; it goes to label 2: label 2's bottom (and c2) is
  // gone, label 1's top is between 1 and 2 now; label 1 keeps its surface.
  ASSERT_EQ(out.triangles.size(), 30u);
  int between = 0;
  for (std::size_t i = 0; i < out.triangles.size(); ++i)
    if (out.label_back[i] == 1 && out.label_front[i] == 2) ++between;
  EXPECT_EQ(between, 10);
  EXPECT_EQ(out.vertices.size(), 13u);
  const eval::ValidationResult v = eval::validate_interface_mesh(out, nullptr);
  for (const auto& i : v.issues) ADD_FAILURE() << i.check << " " << i.where << ": " << i.message;
}


/// A lens of label 1 in label 0 over a hexagon of doubles on the plane z = x + 1 (the plane
/// and the truncated doubles of inverted_background_layer()): its bottom is a fan around c1
/// on the plane (one group, normal down), its top a fan around c2, `lift` above the plane
/// in z. With lift = 1e-20, c2's doubles lie below the plane: on the doubles the whole lens
/// is turned inside out (the winding rule: label 1's winding number -1, not 0, in front of
/// its 1 | 0 triangles), no triangle flipped against its own plane or degenerate, none
/// intersecting. Every vertex is an input contour vertex and every rim edge an input
/// contour edge carried by the lens's triangles alone, so no collapse, removal (shell()) or
/// hand-over (which a part facing one label does not get anyway) may touch it. `dx` moves
/// the lens along x by a double (a second lens beside the first, same rounding); `dy` moves
/// c1 by -dy and c2 by +dy along y (off the line y = 0.5 that rim vertices 0 and 3 are on;
/// the rounding of c2 is the same).
void add_lens(ExactMesh& m, const FT& lift, double dx, double dy = 0) {
  const FT x0 = FT(0.5) + FT(std::ldexp(1.0, -53)) + dx;
  constexpr int n = 6;
  const int first = int(m.points.size());
  for (int k = 0; k < n; ++k) {
    const double u = std::ldexp(std::round(std::ldexp(0.5 + 0.75 * std::cos(2 * M_PI * k / n), 20)), -20) + dx;
    const double v = std::ldexp(std::round(std::ldexp(0.5 + 0.5 * std::sin(2 * M_PI * k / n), 20)), -20);
    m.points.emplace_back(u, v, u + 1);
  }
  m.points.emplace_back(0.25 + dx, 0.5 - dy, 1.25 + dx);   // c1, on the plane
  m.points.emplace_back(x0, FT(0.5 + dy), x0 + 1 + lift);  // c2
  m.contour.resize(m.points.size(), 1);
  const int c1 = first + n, c2 = first + n + 1;
  const K::Point_3 above(0.29 + dx, 0.5, 1.74 + dx), below(0.71 + dx, 0.5, 1.26 + dx);
  std::vector<std::array<int, 3>> bottom;
  for (int k = 0; k < n; ++k) {
    const int u = first + k, w = first + (k + 1) % n;
    bottom.push_back({u, w, c1});
    add_group(m, {{u, w, c2}}, 1, 0, below);  // the top: label 1 below it
    const int e = int(m.contour_edges.size());
    m.contour_edges.push_back({u, w, e});
  }
  add_group(m, bottom, 1, 0, above);  // the bottom: label 1 above it
}

/// round_exact_mesh(m, rr) with what every repair test asks of it: no defect left, no
/// vertex collapsed, and the validator (`v`) without issues.
meshing::InterfaceMesh rounded_valid(const ExactMesh& m, RoundingReport& rr, eval::ValidationResult& v) {
  meshing::InterfaceMesh out = round_exact_mesh(m, rr);
  EXPECT_TRUE(rr.defects.empty()) << rr.defects.front();
  EXPECT_EQ(rr.max_collapse, 0.0);
  v = eval::validate_interface_mesh(out, nullptr);
  for (const auto& i : v.issues) ADD_FAILURE() << i.check << " " << i.where << ": " << i.message;
  return out;
}

/// The output vertex of every exact point of `m` (its double, found in `out`); a point with
/// no output vertex at its double (it moved) fails the test and maps to -1.
std::vector<int> output_vertex_of_points(const ExactMesh& m, const meshing::InterfaceMesh& out) {
  std::vector<int> id(m.points.size(), -1);
  for (std::size_t p = 0; p < m.points.size(); ++p) {
    const Point3 d{CGAL::to_double(m.points[p].x().exact()), CGAL::to_double(m.points[p].y().exact()),
                   CGAL::to_double(m.points[p].z().exact())};
    for (std::size_t i = 0; i < out.vertices.size(); ++i)
      if (out.vertices[i] == d) id[p] = int(i);
    EXPECT_GE(id[p], 0) << "point " << p << " moved";
  }
  return id;
}

/// A triangle's corners rotated to start at the smallest (same orientation).
std::array<int, 3> canonical(std::array<int, 3> t) {
  std::rotate(t.begin(), std::min_element(t.begin(), t.end()), t.end());
  return t;
}

TEST(Rounding, AnInvertedPartFacingOneLabelOnlyIsTurnedRightSideOut) {
  // Lens A (points 0-7) inverted by the doubles, lens B (points 8-15) sound: its c2 is
  // 2^-40 above the plane, which the doubles keep. Without the fourth run's reversal
  // (Repairer::reversals()) no run repairs anything and lens A is reported as an inverted
  // pocket (checked by switching it off in kRuns).
  ExactMesh m;
  add_lens(m, FT(1) / FT(1e20), 0);
  add_lens(m, FT(std::ldexp(1.0, -40)), 4);
  const double cx = CGAL::to_double(m.points[7].x().exact()), cz = CGAL::to_double(m.points[7].z().exact());
  EXPECT_GT(m.points[7].z() - m.points[7].x() - 1, 0);
  EXPECT_LT(FT(cz) - FT(cx) - 1, 0);  // A's c2 is below the plane on the doubles
  RoundingReport rr;
  eval::ValidationResult v;
  const meshing::InterfaceMesh out = rounded_valid(m, rr, v);
  EXPECT_EQ(rr.repairs, 1u);  // one edit: the reversal
  // No vertex moved: the output's vertices are the points' doubles.
  ASSERT_EQ(out.vertices.size(), m.points.size());
  const std::vector<int> id = output_vertex_of_points(m, out);
  // Same triangles (corners and orientation); lens A's labels swapped (0 behind, 1 in
  // front), lens B's kept (1 behind, 0 in front).
  ASSERT_EQ(out.triangles.size(), 24u);
  std::vector<std::array<int, 3>> expected;
  for (const ExactGroup& g : m.groups)
    for (const auto& t : g.tris) expected.push_back(canonical({id[std::size_t(t[0])], id[std::size_t(t[1])], id[std::size_t(t[2])]}));
  for (std::size_t i = 0; i < out.triangles.size(); ++i) {
    const std::array<int, 3> t = canonical(out.triangles[i]);
    EXPECT_NE(std::find(expected.begin(), expected.end(), t), expected.end()) << "triangle " << i;
    const bool in_a = std::all_of(t.begin(), t.end(), [&](int x) {
      return std::find(id.begin(), id.begin() + 8, x) != id.begin() + 8;
    });
    EXPECT_EQ(out.label_back[i], in_a ? 0 : 1) << "triangle " << i;
    EXPECT_EQ(out.label_front[i], in_a ? 1 : 0) << "triangle " << i;
  }
  // Every input contour edge still carried (by two triangles, once each way).
  for (const auto& [a, b, e] : m.contour_edges) {
    int forward = 0, backward = 0;
    for (const auto& t : out.triangles)
      for (int k = 0; k < 3; ++k) {
        const int p = t[std::size_t(k)], q = t[std::size_t((k + 1) % 3)];
        forward += p == id[std::size_t(a)] && q == id[std::size_t(b)];
        backward += p == id[std::size_t(b)] && q == id[std::size_t(a)];
      }
    EXPECT_EQ(forward, 1) << "contour edge " << e;
    EXPECT_EQ(backward, 1) << "contour edge " << e;
  }
}

/// Lens A of add_lens() (lift 1e-20: inside out on the doubles; c1 and c2 moved off the
/// line y = 0.5 that two rim vertices are on, by dy = 1/8) and, over the same hexagon rim, a
/// sound lens S of label 1 above it: its bottom a fan around c3 (2^-8 above the plane in z),
/// its top a fan around c4 (2^-7 above), both apexes doubles at (0.5, 0.5625), so the four
/// fans are nested tents that meet at the rim only (label 0 between A's top and S's
/// bottom). Every rim edge carries four triangles, all with label 1 behind, so the closed
/// sets of label 1's surface through a triangle of A (thin_parts()) are not A alone: A and
/// S together (24 triangles) is one too, facing label 0 only. Every vertex is an input
/// contour vertex, every rim edge an input contour edge.
ExactMesh lens_under_a_sound_lens() {
  ExactMesh m;
  add_lens(m, FT(1) / FT(1e20), 0, 0.125);  // points 0-5 rim, 6 c1, 7 c2
  m.points.emplace_back(0.5, 0.5625, 1.5 + std::ldexp(1.0, -8));  // c3 = 8
  m.points.emplace_back(0.5, 0.5625, 1.5 + std::ldexp(1.0, -7));  // c4 = 9
  m.contour.resize(m.points.size(), 1);
  const K::Point_3 in_s(0.5, 0.5625, 1.5 + 1.5 * std::ldexp(1.0, -8));  // above c3, below c4
  for (int k = 0; k < 6; ++k) {
    const int u = k, w = (k + 1) % 6;
    add_group(m, {{u, w, 8}}, 1, 0, in_s);  // S's bottom: label 1 above it
    add_group(m, {{u, w, 9}}, 1, 0, in_s);  // S's top: label 1 below it
  }
  return m;
}

TEST(Rounding, AReversalThatWouldTurnASoundPartInsideOutIsRefused) {
  // The first three runs edit A (edge insertions, a flip, fusions: S's fans carry the rim
  // edges too, so A's rim triangles are not their only carriers) and end on one violation,
  // label 1's winding number -1 in front of A. In the fourth run the first reversal tried
  // for it (Repairer::reversals(); traced with a print) is the 24-triangle part A + S:
  // swapping its labels puts A right side out and S inside out, the violations stay at 1,
  // so it must be refused; the next, A alone (12 triangles), leaves none and is kept. With
  // the "violations fall" check dropped (every reversal kept) the fourth run swaps A + S
  // back and forth, ends inverted and is discarded: the output is the first run's, with the
  // inverted pocket, and this test fails (checked, docs/core.md).
  const ExactMesh m = lens_under_a_sound_lens();
  const double cx = CGAL::to_double(m.points[7].x().exact()), cz = CGAL::to_double(m.points[7].z().exact());
  EXPECT_LT(FT(cz) - FT(cx) - 1, 0);  // A's c2 is below the plane on the doubles
  RoundingReport rr;
  eval::ValidationResult v;
  const meshing::InterfaceMesh out = rounded_valid(m, rr, v);
  // No vertex moved.
  ASSERT_EQ(out.vertices.size(), m.points.size());
  const std::vector<int> id = output_vertex_of_points(m, out);
  // S's 12 triangles (the groups after A's): each still there, same corners and
  // orientation, labels kept (1 behind, 0 in front); every other triangle is A's (a corner
  // c1 or c2), labels swapped (0 behind, 1 in front).
  std::vector<std::array<int, 3>> s_tris;
  for (std::size_t g = 0; g < m.groups.size(); ++g)
    for (const auto& t : m.groups[g].tris)
      if (std::count(t.begin(), t.end(), 8) + std::count(t.begin(), t.end(), 9) == 1)
        s_tris.push_back(canonical({id[std::size_t(t[0])], id[std::size_t(t[1])], id[std::size_t(t[2])]}));
  ASSERT_EQ(s_tris.size(), 12u);
  std::size_t s_found = 0, s_kept = 0, a_tris = 0, a_swapped = 0;
  for (std::size_t i = 0; i < out.triangles.size(); ++i) {
    const std::array<int, 3> t = canonical(out.triangles[i]);
    const bool in_s = std::find(s_tris.begin(), s_tris.end(), t) != s_tris.end();
    const bool in_a = std::find(t.begin(), t.end(), id[6]) != t.end() || std::find(t.begin(), t.end(), id[7]) != t.end();
    EXPECT_NE(in_s, in_a) << "triangle " << i;
    if (in_s) {
      ++s_found;
      s_kept += out.label_back[i] == 1 && out.label_front[i] == 0;
    } else if (in_a) {
      ++a_tris;
      a_swapped += out.label_back[i] == 0 && out.label_front[i] == 1;
    }
  }
  EXPECT_EQ(s_found, 12u);
  EXPECT_EQ(s_kept, 12u);
  EXPECT_GE(a_tris, 1u);
  EXPECT_EQ(a_swapped, a_tris);
  std::printf("[ measured ] lens A under sound lens S: %zu repairs, %zu defects, %zu validator issues; "
              "S: %zu of 12 triangles kept with labels 1|0; A: %zu of %zu triangles swapped to 0|1\n",
              rr.repairs, rr.defects.size(), v.issues.size(), s_kept, a_swapped, a_tris);
}

/// A thin wedge of label 2 in label 0: an upper sheet on the plane z = -1 - 2^-35 y (p, q,
/// r2; p, r2, r1) and a lower one on z = -1 - 2^-34 y (a fan around x), meeting at the rim
/// edge pq (y = 0, z = -1), closed at y = 1 and by the sides x = 0 and x = 1. x, on the lower
/// sheet at y = 2^-20, is exactly 2^-54 below the plane z = -1, which its z's double (the
/// truncated CGAL::to_double of the exact value, as ExactMesh::doubles says) drops: on the
/// doubles x is on z = -1, 2^-55 above the upper sheet, so the lower sheet's triangles at x
/// pierce it. pq is an input contour edge carried by the two sheets' rim triangles (p, q,
/// r2) and (p, q, x) alone; every vertex is an input contour vertex (no collapse), and x is
/// too far from pq for an insertion into it (2^-20 against the output precision). The
/// cheapest repair, the insertion of x into (p, q, r2), puts (p, q, x) onto the lower
/// sheet's rim triangle: a flat pocket of label 0 between two 2 | 0 triangles whose fusion
/// would take both and uncover pq (stress seed 12448: the same on a layer of label 3).
ExactMesh thin_wedge() {
  const FT s = FT(std::ldexp(1.0, -34)), t = FT(std::ldexp(1.0, -35)), e = FT(std::ldexp(1.0, -20));
  ExactMesh m;
  m.points = {K::Point_3(0, 0, -1), K::Point_3(1, 0, -1),                  // p 0, q 1
              K::Point_3(0, 1, FT(-1) - t), K::Point_3(1, 1, FT(-1) - t),  // r1 2, r2 3
              K::Point_3(0, 1, FT(-1) - s), K::Point_3(1, 1, FT(-1) - s),  // l1 4, l2 5
              K::Point_3(FT(0.5), e, FT(-1) - s * e)};                     // x 6
  m.contour.assign(m.points.size(), 1);
  m.contour_edges = {{0, 1, 0}};
  const K::Point_3 in(0.5, 0.5, FT(-1) - (FT(3) * t + s) / FT(8));  // between the sheets at y = 1/2
  add_group(m, {{0, 1, 3}, {0, 3, 2}}, 2, 0, in);                        // upper sheet
  add_group(m, {{0, 1, 6}, {1, 5, 6}, {5, 4, 6}, {4, 0, 6}}, 2, 0, in);  // lower sheet
  add_group(m, {{2, 3, 5}, {2, 5, 4}}, 2, 0, in);                        // y = 1
  add_group(m, {{0, 2, 4}}, 2, 0, in);                                   // x = 0
  add_group(m, {{1, 3, 5}}, 2, 0, in);                                   // x = 1
  return m;
}

TEST(Rounding, NoEditMakesAFlatPocketWhoseFusionWouldUncoverAContourEdge) {
  const ExactMesh m = thin_wedge();
  EXPECT_EQ(CGAL::to_double(m.points[6].z().exact()), -1.0);  // x's double is on z = -1
  EXPECT_LT(m.points[6].z(), -1);
  // The first three runs take the insertion of x into (p, q, r2) and end on the pair (p, q,
  // x) they cannot fuse; the fourth refuses it (Repairer::makes_unfusable_pair()), repairs
  // the pierced sheet by flips and edge insertions and turns the part (p, q, x, r2), inverted
  // by the doubles, right side out (Repairer::reversals()). With either rule switched off in
  // kRuns the pair is what is left (checked).
  RoundingReport rr;
  eval::ValidationResult v;
  const meshing::InterfaceMesh out = rounded_valid(m, rr, v);
  // No two triangles on the same corners.
  std::vector<std::array<int, 3>> corners;
  for (auto t : out.triangles) {
    std::sort(t.begin(), t.end());
    corners.push_back(t);
  }
  std::sort(corners.begin(), corners.end());
  EXPECT_EQ(std::adjacent_find(corners.begin(), corners.end()), corners.end());
  // No vertex moved, and pq is still a mesh edge.
  ASSERT_EQ(out.vertices.size(), m.points.size());
  auto vertex = [&](int p) {
    const Point3 d{CGAL::to_double(m.points[std::size_t(p)].x().exact()),
                   CGAL::to_double(m.points[std::size_t(p)].y().exact()),
                   CGAL::to_double(m.points[std::size_t(p)].z().exact())};
    for (std::size_t i = 0; i < out.vertices.size(); ++i)
      if (out.vertices[i] == d) return int(i);
    return -1;
  };
  for (int p = 0; p < int(m.points.size()); ++p) EXPECT_GE(vertex(p), 0) << "point " << p << " moved";
  const int p = vertex(0), q = vertex(1);
  int carriers = 0;
  for (const auto& t : out.triangles)
    carriers += std::count(t.begin(), t.end(), p) + std::count(t.begin(), t.end(), q) == 2;
  EXPECT_EQ(carriers, 2);
}

}  // namespace
}  // namespace xsect::core::internal
