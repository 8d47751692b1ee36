// White-box tests of the 3D stage (diagram -> interfaces -> conforming mesh) on hand-made
// front pieces of full sections, checked against shapes computed by hand and against a
// plain-double evaluation of DESIGN.md §2 (label of the earliest-arriving front).
#include <gtest/gtest.h>

#include <cmath>
#include <map>

#include "common/lcg.h"
#include "common/point_in_surface.h"
#include "internal/diagram_build.h"
#include "internal/diagram_reconstruct.h"
#include "internal/pieces.h"
#include "internal/polyhedron_convex.h"
#include "xsect/meshing/label_stats.h"

namespace xsect::core::internal {
namespace {

/// In-plane halfplane a*s + b*t + c <= 0 in a section's (u, v) coordinates.
struct HalfPlane2 {
  double a, b, c;
};

struct HandSection {
  Point3 o, u, v;
  /// Convex labelled regions, each an intersection of halfplanes; together they tile the plane.
  std::vector<std::pair<std::vector<HalfPlane2>, int>> regions;
};

K::Vector_3 ev(const Point3& p) { return {p.x, p.y, p.z}; }

std::vector<Piece> box_pieces(const Box3& b) {
  std::vector<Piece> out;
  const double lo[3] = {b.min.x, b.min.y, b.min.z}, hi[3] = {b.max.x, b.max.y, b.max.z};
  for (int axis = 0; axis < 3; ++axis)
    for (int is_max = 0; is_max < 2; ++is_max) {
      Piece p;
      p.section = -(2 * axis + is_max + 1);
      p.label = 0;
      FT g[3] = {0, 0, 0};
      g[axis] = is_max ? -1 : 1;
      p.tau_grad = K::Vector_3(g[0], g[1], g[2]);
      p.tau_const = is_max ? FT(hi[axis]) : FT(-lo[axis]);
      p.bbox = CGAL::Bbox_3(lo[0], lo[1], lo[2], hi[0], hi[1], hi[2]);
      out.push_back(p);
    }
  return out;
}

std::vector<Piece> make_pieces(const Box3& box, const std::vector<HandSection>& secs) {
  std::vector<Piece> out = box_pieces(box);
  for (std::size_t si = 0; si < secs.size(); ++si) {
    const HandSection& s = secs[si];
    const K::Vector_3 n = CGAL::cross_product(ev(s.u), ev(s.v));
    const K::Point_3 o(s.o.x, s.o.y, s.o.z);
    const FT h0 = -(n * (o - CGAL::ORIGIN));  // h(y) = n·y + h0
    for (const auto& [hps, label] : s.regions)
      for (int side = 0; side < 2; ++side) {
        Piece p;
        p.section = static_cast<int>(si);
        p.label = label;
        for (const auto& hp : hps) {
          // a*s + b*t + c with s = u·(y-o), t = v·(y-o).
          const K::Vector_3 w = FT(hp.a) * ev(s.u) + FT(hp.b) * ev(s.v);
          const FT c = FT(hp.c) - w * (o - CGAL::ORIGIN);
          p.bounds.emplace_back(w.x(), w.y(), w.z(), c);
        }
        const FT sg = side == 0 ? 1 : -1;  // side 0: h >= 0, tau = h; side 1: h <= 0, tau = -h
        p.bounds.emplace_back(-sg * n.x(), -sg * n.y(), -sg * n.z(), -sg * h0);
        p.tau_grad = sg * n;
        p.tau_const = sg * h0;
        p.bbox = CGAL::Bbox_3(box.min.x, box.min.y, box.min.z, box.max.x, box.max.y, box.max.z);
        out.push_back(p);
      }
  }
  return out;
}

/// A square [-r, r]^2 of `label` in a plane whose other points are label 0.
std::vector<std::pair<std::vector<HalfPlane2>, int>> square_image(double r, int label) {
  return {{{{1, 0, -r}, {-1, 0, -r}, {0, 1, -r}, {0, -1, -r}}, label},
          {{{-1, 0, r}}, 0},                              // s >= r
          {{{1, 0, r}}, 0},                               // s <= -r
          {{{1, 0, -r}, {-1, 0, -r}, {0, -1, r}}, 0},     // |s| <= r, t >= r
          {{{1, 0, -r}, {-1, 0, -r}, {0, 1, r}}, 0}};     // |s| <= r, t <= -r
}

/// DESIGN §2 in doubles: label of the earliest front whose piece contains y.
int label_at(const std::vector<Piece>& pieces, const Point3& y) {
  double best = HUGE_VAL;
  int label = -1;
  for (const auto& p : pieces) {
    bool in = true;
    for (const auto& b : p.bounds)
      if (CGAL::to_double(b.a()) * y.x + CGAL::to_double(b.b()) * y.y +
              CGAL::to_double(b.c()) * y.z + CGAL::to_double(b.d()) > 0)
        in = false;
    if (!in) continue;
    const double tau = CGAL::to_double(p.tau_grad.x()) * y.x + CGAL::to_double(p.tau_grad.y()) * y.y +
                       CGAL::to_double(p.tau_grad.z()) * y.z + CGAL::to_double(p.tau_const);
    if (tau < best) {
      best = tau;
      label = p.label;
    }
  }
  return label;
}

/// Every directed edge matched by its reverse: closed and consistently oriented.
bool is_closed_and_oriented(const meshing::LabelSurface& s) {
  std::map<std::pair<int, int>, int> e;
  for (const auto& t : s.triangles)
    for (int k = 0; k < 3; ++k) ++e[{t[k], t[(k + 1) % 3]}];
  for (const auto& [ab, n] : e) {
    auto it = e.find({ab.second, ab.first});
    if (it == e.end() || it->second != n) return false;
  }
  return true;
}

using xsect::test::is_inside;

Reconstruction run(const std::vector<Piece>& pieces, const Box3& box, int threads = 1) {
  Reconstruction r;
  ReconstructOptions opt;
  opt.threads = threads;
  reconstruct_from_pieces(pieces, box, opt, {}, r);
  return r;
}

bool has_vertex(const meshing::InterfaceMesh& m, const Point3& p) {
  for (const auto& v : m.vertices)
    if (v == p) return true;
  return false;
}

const Box3 kCube{{-1, -1, -1}, {1, 1, 1}};

TEST(ConvexPolyhedron, ClipSplitsTheBoxIntoTwoValidPartsOfExactVolume) {
  PlaneTable t;
  ConvexPolyhedron box = make_box_polyhedron(kCube, t);
  ASSERT_TRUE(is_valid(box, t));
  EXPECT_EQ(volume(box), FT(8));
  // Plane x + y + z = 1/2 cuts three edges... and passes through no vertex.
  ClipResult r = clip(box, t.intern(K::Plane_3(1, 1, 1, FT(-1) / 2)), t);
  ASSERT_TRUE(r.split());
  EXPECT_TRUE(is_valid(*r.inside, t));
  EXPECT_TRUE(is_valid(*r.outside, t));
  EXPECT_EQ(volume(*r.inside) + volume(*r.outside), FT(8));
  // A plane through four vertices (the diagonal x = y) splits the box into two prisms.
  ClipResult d = clip(box, t.intern(K::Plane_3(1, -1, 0, 0)), t);
  ASSERT_TRUE(d.split());
  EXPECT_TRUE(is_valid(*d.inside, t));
  EXPECT_EQ(volume(*d.inside), FT(4));
  EXPECT_EQ(d.inside->vertices.size(), 6u);
  // Planes touching the box only in a face or an edge do not split it.
  EXPECT_FALSE(clip(box, t.intern(K::Plane_3(1, 0, 0, -1)), t).split());
  ClipResult e = clip(box, t.intern(K::Plane_3(1, 1, 0, -2)), t);
  EXPECT_FALSE(e.split());
  EXPECT_TRUE(e.inside.has_value());
}

TEST(ConvexPolyhedron, VertexSideFromPlaneDeterminantsAgreesWithTheExactPoint) {
  // Random planes with double coefficients (rational canonical forms of many digits), and
  // test planes through the vertex (a 4th plane through it: on) or within 1e-15 of it (the
  // interval filter fails and the integer determinants decide; for our three-plane points
  // the scaled intervals of their cached homogeneous coordinates decide first).
  PlaneTable t;
  test::Lcg rnd{12345};
  int on = 0, neg = 0, pos = 0;
  for (int trial = 0; trial < 200; ++trial) {
    K::Plane_3 pl[3];
    for (auto& p : pl) p = K::Plane_3(rnd(), rnd(), rnd(), rnd());
    const auto x = CGAL::intersection(pl[0], pl[1], pl[2]);
    const K::Point_3* v = x ? boost::get<K::Point_3>(&*x) : nullptr;
    ASSERT_NE(v, nullptr);
    const VertexPlanes def = {t.intern(pl[0]).id, t.intern(pl[1]).id, t.intern(pl[2]).id};
    // Our lazy point (integer Cramer; exact side tests on its cached homogeneous
    // coordinates) is the same exact point.
    const K::Point_3 ours = three_plane_point(def, t);
    // A plane through v (a combination of two defining planes), then shifted by +-1e-15.
    const K::Vector_3 n = pl[0].orthogonal_vector() * FT(rnd()) + pl[1].orthogonal_vector() * FT(rnd());
    const FT d0 = -(n * (*v - CGAL::ORIGIN));
    // (1e-15: decided by the tight filter on the cached homogeneous coordinates once they
    // exist; 1e-40: below its resolution too, decided by the integer products.)
    for (const FT& shift : {FT(0), FT(1e-15), FT(-1e-15), FT(1e-40), FT(-1e-40), FT(rnd())}) {
      const K::Plane_3 test(n.x(), n.y(), n.z(), d0 + shift);
      const OrientedPlane h = t.intern(test);
      for (const OrientedPlane o : {h, OrientedPlane{h.id, !h.flip}}) {
        const CGAL::Oriented_side want = t.oriented(o).oriented_side(*v);
        const int got = vertex_side(*v, def, o, t);
        EXPECT_EQ(got, want == CGAL::ON_NEGATIVE_SIDE ? -1 : (want == CGAL::ON_POSITIVE_SIDE ? 1 : 0))
            << "trial " << trial;
        EXPECT_EQ(vertex_side(ours, def, o, t), got) << "trial " << trial;
        (got == 0 ? on : got < 0 ? neg : pos)++;
      }
    }
    EXPECT_EQ(vertex_side(*v, def, t.intern(pl[1]), t), 0);
    EXPECT_TRUE(ours == *v) << "trial " << trial;  // exact comparison (after the side tests)
  }
  EXPECT_EQ(on, 400);  // the planes through v, both orientations
  EXPECT_GT(neg, 300);
  EXPECT_GT(pos, 300);
}

TEST(ReconstructDiagram, OneFullPlaneOfOneLabelGivesTheBisectorSolidOfVolumeSevenThirds) {
  const auto pieces = make_pieces(kCube, {{{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {{{}, 1}}}});
  const Reconstruction r = run(pieces, kCube);
  const auto s = meshing::extract_label_surface(r.interfaces, 1);
  ASSERT_FALSE(s.triangles.empty());
  EXPECT_TRUE(is_closed_and_oriented(s));
  const auto st = meshing::label_stats(s);
  // |z| < min(1-|x|, 1-|y|, 1/2): volume 8 E[min(a, b, 1/2)] = 7/3, area 2 + 8 * 1.5 * sqrt(1/2).
  EXPECT_NEAR(st.volume_mm3, 7.0 / 3.0, 1e-12);
  EXPECT_NEAR(st.area_mm2, 2 + 12 * std::sqrt(0.5), 1e-12);
  EXPECT_EQ(st.components, 1u);
  EXPECT_TRUE(has_vertex(r.interfaces, {0.5, 0.5, 0.5}));
  EXPECT_TRUE(has_vertex(r.interfaces, {-0.5, 0.5, -0.5}));
  EXPECT_TRUE(has_vertex(r.interfaces, {1, 1, 0}));
  for (const auto& v : r.interfaces.vertices) EXPECT_LE(std::abs(v.z), 0.5);
  for (std::size_t t = 0; t < r.interfaces.triangles.size(); ++t)
    EXPECT_NE(r.interfaces.label_front[t], r.interfaces.label_back[t]);
  EXPECT_EQ(r.stats.pieces, 8u);
  EXPECT_GE(r.stats.diagram_cells, 8u);
}

TEST(ReconstructDiagram, SquareOnAFullPlaneGivesTheCubeCappedByTheBoxBisectors) {
  const auto pieces = make_pieces(kCube, {{{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, square_image(0.5, 1)}});
  const Reconstruction r = run(pieces, kCube);
  const auto s = meshing::extract_label_surface(r.interfaces, 1);
  EXPECT_TRUE(is_closed_and_oriented(s));
  const auto st = meshing::label_stats(s);
  EXPECT_NEAR(st.volume_mm3, 1.0, 1e-12);
  EXPECT_NEAR(st.area_mm2, 6.0, 1e-12);
  for (double x : {-0.5, 0.5})
    for (double y : {-0.5, 0.5})
      for (double z : {-0.5, 0.5}) EXPECT_TRUE(has_vertex(r.interfaces, {x, y, z}));
  // Only label 1 against label 0 here; owners are the section (0) or a box face.
  for (std::size_t t = 0; t < r.interfaces.triangles.size(); ++t) {
    EXPECT_TRUE(r.interfaces.label_front[t] == 1 || r.interfaces.label_back[t] == 1);
    EXPECT_GE(r.interfaces.owner[t], -6);
  }
}

TEST(ReconstructDiagram, TwoParallelSquaresOfTwoLabelsMeetOnTheirBisector) {
  const Box3 box{{-1, -1, -1.5}, {1, 1, 1.5}};
  const auto pieces = make_pieces(box, {{{0, 0, -0.5}, {1, 0, 0}, {0, 1, 0}, square_image(0.5, 1)},
                                        {{0, 0, 0.5}, {1, 0, 0}, {0, 1, 0}, square_image(0.5, 2)}});
  const Reconstruction r = run(pieces, box);
  for (int l : {1, 2}) {
    const auto s = meshing::extract_label_surface(r.interfaces, l);
    EXPECT_TRUE(is_closed_and_oriented(s)) << "label " << l;
    const auto st = meshing::label_stats(s);
    EXPECT_NEAR(st.volume_mm3, 1.0, 1e-12) << "label " << l;
    EXPECT_NEAR(st.area_mm2, 6.0, 1e-12) << "label " << l;
  }
  double shared = 0;  // the 1|2 interface: the unit square at z = 0, normal from 1 to 2
  for (std::size_t t = 0; t < r.interfaces.triangles.size(); ++t) {
    const auto& tri = r.interfaces.triangles[t];
    const Point3 a = r.interfaces.vertices[tri[0]], b = r.interfaces.vertices[tri[1]],
                 c = r.interfaces.vertices[tri[2]];
    const Point3 n = cross(b - a, c - a);
    if (r.interfaces.label_back[t] == 1 && r.interfaces.label_front[t] == 2) {
      EXPECT_EQ(a.z, 0.0);
      EXPECT_GT(n.z, 0);
      shared += 0.5 * norm(n);
    }
    EXPECT_FALSE(r.interfaces.label_back[t] == 2 && r.interfaces.label_front[t] == 1);
  }
  EXPECT_NEAR(shared, 1.0, 1e-12);
}

TEST(ReconstructDiagram, ExactTiesGoToTheEarlierSectionWhateverTheInsertionOrder) {
  // Two full sections on the plane z = 0 with labels 1 and 2: the same arrival time
  // everywhere, so DESIGN §2's tie rule (earlier section wins) decides all of it. Inserted
  // in either order, section 0 must own everything a section owns.
  const auto pieces = make_pieces(kCube, {{{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {{{}, 1}}},
                                          {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {{{}, 2}}}});
  for (const std::vector<int>& order : {std::vector<int>{0, 1}, std::vector<int>{1, 0}}) {
    const Diagram d = build_diagram(pieces, {}, kCube, 1, {}, order);
    std::map<int, FT> vol;  // by owner label
    for (const DiagramCell& c : d.cells) {
      auto it = vol.find(pieces[std::size_t(c.owner)].label);
      if (it == vol.end()) it = vol.emplace(pieces[std::size_t(c.owner)].label, FT(0)).first;
      it->second += volume(c.poly);
      EXPECT_NE(pieces[std::size_t(c.owner)].section, 1) << "order " << order[0] << "," << order[1];
    }
    EXPECT_TRUE(vol.count(1) && vol.at(1) == FT(7) / FT(3)) << "order " << order[0] << "," << order[1];
    EXPECT_EQ(vol.count(2), 0u) << "order " << order[0] << "," << order[1];
  }
}

TEST(ReconstructDiagram, ThreeOrthogonalPlanesAgreeWithTheEarliestFrontOnAGrid) {
  const Box3 box{{-1.2, -1.1, -1}, {1.1, 1.2, 1.3}};
  const auto pieces = make_pieces(
      box, {{{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, square_image(0.6, 1)},    // z = 0
            {{0, 0, 0}, {0, 1, 0}, {0, 0, 1}, square_image(0.5, 2)},    // x = 0
            {{0, 0, 0}, {0, 0, 1}, {1, 0, 0}, square_image(0.4, 3)}});  // y = 0
  const Reconstruction r1 = run(pieces, box, 1);
  const Reconstruction r2 = run(pieces, box, 2);
  // Deterministic in the thread count.
  ASSERT_EQ(r1.interfaces.vertices, r2.interfaces.vertices);
  ASSERT_EQ(r1.interfaces.triangles, r2.interfaces.triangles);
  std::map<int, meshing::LabelSurface> surf;
  for (int l : {1, 2, 3}) {
    surf[l] = meshing::extract_label_surface(r1.interfaces, l);
    EXPECT_TRUE(is_closed_and_oriented(surf[l])) << "label " << l;
    EXPECT_GT(meshing::label_stats(surf[l]).volume_mm3, 0) << "label " << l;
  }
  int compared = 0, skipped = 0;
  const int n = 13;
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j)
      for (int k = 0; k < n; ++k) {
        const Point3 y{box.min.x + (i + 0.5) * (box.max.x - box.min.x) / n,
                       box.min.y + (j + 0.5) * (box.max.y - box.min.y) / n,
                       box.min.z + (k + 0.5) * (box.max.z - box.min.z) / n};
        const int l = label_at(pieces, y);
        bool near_interface = false;  // labels differ within 1e-4: too close to call
        for (int a = 0; a < 3 && !near_interface; ++a)
          for (double sg : {-1e-4, 1e-4}) {
            Point3 q = y;
            (a == 0 ? q.x : a == 1 ? q.y : q.z) += sg;
            near_interface |= label_at(pieces, q) != l;
          }
        if (near_interface) {
          ++skipped;
          continue;
        }
        int found = 0;
        for (auto& [lab, s] : surf)
          if (is_inside(s, y)) found = found ? -1 : lab;
        EXPECT_EQ(found, l) << "at " << y.x << " " << y.y << " " << y.z;
        ++compared;
      }
  EXPECT_GT(compared, n * n * n * 9 / 10);
  EXPECT_LT(skipped, n * n * n / 10);
}

}  // namespace
}  // namespace xsect::core::internal
