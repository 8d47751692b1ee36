// build_pieces (private contract src/internal/pieces.h) against a plain-double evaluator of
// DESIGN §2: tau_Q(y) = max(a(p)/w, |h|), label = E_Q(p); plus the exact 2D invariants of
// the extended image (exact area cover, continuity of a, labels on K).
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <iostream>
#include <map>
#include <random>

#include "internal/pieces.h"
#include "internal/pieces_2d.h"
#include "xsect/common/errors.h"
#include "xsect/core/reconstruct.h"
#include "xsect/eval/sphere_phantom.h"
#include "xsect/eval/validate_output.h"
#include "xsect/sections/io.h"

namespace xsect::core::internal {
namespace {

using sections::Label;

// ---------- plain-double reference (DESIGN §2), convex K only ----------

bool in_ring(const Ring2& r, const Point2& p) {
  bool in = false;
  for (std::size_t i = 0, j = r.size() - 1; i < r.size(); j = i++) {
    const Point2 &a = r[i], &b = r[j];
    if ((a.y > p.y) != (b.y > p.y) && p.x < (b.x - a.x) * (p.y - a.y) / (b.y - a.y) + a.x) in = !in;
  }
  return in;
}
bool in_poly(const Polygon2WithHoles& P, const Point2& p) {
  if (!in_ring(P.outer, p)) return false;
  for (const auto& h : P.holes)
    if (in_ring(h, p)) return false;
  return true;
}
Label image_label(const sections::Section& s, const Point2& p) {
  for (const auto& r : s.regions)
    if (in_poly(r.shape, p)) return r.label;
  return 0;
}

struct Ref {
  double tau;
  Label label;
};

/// Reference for a full section or a convex known polygon (counter-clockwise, no holes).
Ref reference(const sections::Section& s, const Point3& y, double w) {
  const Vector3 n = (1 / norm(s.normal())) * s.normal();
  const double h = dot(y - s.origin, n);
  const Point2 p = s.to_plane(y);
  if (!s.known) return {std::abs(h), image_label(s, p)};
  const Ring2& K = (*s.known)[0].outer;
  double a = 0;
  std::size_t best = 0;
  for (std::size_t i = 0; i < K.size(); ++i) {
    const Point2 &P = K[i], &Q = K[(i + 1) % K.size()];
    const double dx = Q.x - P.x, dy = Q.y - P.y, l = std::hypot(dx, dy);
    const double d = (dy * (p.x - P.x) - dx * (p.y - P.y)) / l;
    if (d > a) a = d, best = i;
  }
  if (a == 0) return {std::abs(h), image_label(s, p)};
  const Point2 &P = K[best], &Q = K[(best + 1) % K.size()];
  const double dx = Q.x - P.x, dy = Q.y - P.y, l2 = dx * dx + dy * dy;
  double t = ((p.x - P.x) * dx + (p.y - P.y) * dy) / l2;
  // the label just inside the edge at the foot, nudged inwards and off the edge's ends
  // (reference only)
  const double l = std::sqrt(l2);
  t = std::min(1 - 1e-6 / l, std::max(1e-6 / l, t));
  const Point2 foot{P.x + t * dx - 1e-9 * dy / l, P.y + t * dy + 1e-9 * dx / l};
  return {std::max(a / w, std::abs(h)), image_label(s, foot)};
}

// ---------- evaluating the pieces exactly ----------

struct Hit {
  FT tau;
  Label label = -1;
  int closed = 0, open = 0;  ///< pieces containing y (closed / strictly inside)
};

Hit evaluate(const FrontPieces& fp, int section, const K::Point_3& y) {
  Hit hit;
  bool first = true;
  for (const auto& p : fp.pieces) {
    if (p.section != section) continue;
    bool in = true, strict = true;
    for (const auto& pl : p.bounds) {
      const auto side = pl.oriented_side(y);
      if (side == CGAL::ON_POSITIVE_SIDE) in = false;
      if (side != CGAL::ON_NEGATIVE_SIDE) strict = false;
    }
    if (!in) continue;
    ++hit.closed;
    hit.open += strict;
    const FT tau = p.tau_grad * (y - CGAL::ORIGIN) + p.tau_const;
    if (first || tau < hit.tau) hit.tau = tau;
    first = false;
  }
  // Pieces carry no labels: the label is the extended image at the foot (DESIGN §2).
  if (!first) hit.label = fp.images[std::size_t(section)].label_at(y);
  return hit;
}

sections::Section plane_z0() {
  sections::Section s;
  s.id = "q";
  s.origin = {0, 0, 0};
  return s;
}

Ring2 ngon(Point2 c, double r, int n, double phase = 0.1) {
  Ring2 out;
  for (int i = 0; i < n; ++i) {
    const double a = phase + 2 * M_PI * i / n;
    out.push_back({c.x + r * std::cos(a), c.y + r * std::sin(a)});
  }
  return out;
}

ResolvedBox cube(double r) {
  ResolvedBox b;
  b.box = {{-r, -r, -r}, {r, r, r}};
  b.from_input = true;
  return b;
}

/// Compares the minimum over the section's pieces with the reference at random points of
/// the box whose foot lies in the box cross-section; returns (label checks, tau checks).
std::pair<int, int> compare_with_reference(const sections::SectionSet& set, const ResolvedBox& box,
                                           double w, int samples, unsigned seed) {
  ReconstructOptions opt;
  opt.extension_speed = w;
  const auto pieces = build_pieces(set, box, opt);
  std::mt19937 rng(seed);
  const Box3& b = box.box;
  std::uniform_real_distribution<double> X(b.min.x, b.max.x), Y(b.min.y, b.max.y), Z(b.min.z, b.max.z);
  int labels = 0, taus = 0;
  const auto& s = set.sections[0];
  for (int k = 0; k < samples; ++k) {
    const Point3 y{X(rng), Y(rng), Z(rng)};
    const Vector3 n = (1 / norm(s.normal())) * s.normal();
    const Point3 foot = y - dot(y - s.origin, n) * n;
    const double m = 1e-6;
    if (foot.x < b.min.x + m || foot.x > b.max.x - m || foot.y < b.min.y + m ||
        foot.y > b.max.y - m || foot.z < b.min.z + m || foot.z > b.max.z - m)
      continue;
    const Hit hit = evaluate(pieces, 0, K::Point_3(y.x, y.y, y.z));
    const Ref ref = reference(s, y, w);
    EXPECT_GE(hit.closed, 1) << "gap at " << y.x << "," << y.y << "," << y.z;
    EXPECT_LE(hit.open, 1) << "overlap at " << y.x << "," << y.y << "," << y.z;
    EXPECT_NEAR(CGAL::to_double(hit.tau), ref.tau, 1e-9 * (1 + ref.tau));
    ++taus;
    // Label only away from label boundaries: the reference agrees with itself nearby.
    bool stable = true;
    for (const Point3 d : {Point3{1e-5, 0, 0}, Point3{-1e-5, 0, 0}, Point3{0, 1e-5, 0},
                           Point3{0, -1e-5, 0}, Point3{0, 0, 1e-5}, Point3{0, 0, -1e-5}})
      if (reference(s, y + d, w).label != ref.label) stable = false;
    if (!stable) continue;
    EXPECT_EQ(hit.label, ref.label) << "at " << y.x << "," << y.y << "," << y.z;
    ++labels;
  }
  return {labels, taus};
}

// ---------- exact 2D invariants ----------

FT area2(const Ring2E& r) {
  FT a = 0;
  for (std::size_t i = 0; i < r.size(); ++i) {
    const auto &p = r[i], &q = r[(i + 1) % r.size()];
    a += p.x() * q.y() - q.x() * p.y();
  }
  return a;
}
bool contains_closed(const Ring2E& r, const Point2E& p) {
  for (std::size_t i = 0; i < r.size(); ++i)
    if (CGAL::orientation(r[i], r[(i + 1) % r.size()], p) == CGAL::RIGHT_TURN) return false;
  return true;
}

struct Image2 {
  Ring2E domain;
  std::vector<LabelledConvex2> parts;
};

Image2 image_2d(const sections::Section& s, const Ring2E& domain) {
  KnownImage2 img = label_known_region(s, domain);
  Image2 out{domain, std::move(img.inside)};
  if (s.known) {
    auto ext = extend_image(s, img.boundaries, domain);
    out.parts.insert(out.parts.end(), ext.begin(), ext.end());
  }
  return out;
}

/// Every part convex CCW inside D; areas add up to D's exactly; a >= 0 and continuous at
/// every part vertex (all parts containing the vertex agree on a; inside K a = 0).
/// `exactly_continuous` false: a may jump by a relative 1e-12 at a vertex (skeleton vertices
/// placed on their best-conditioned bisector, docs/core-fronts.md step 5).
void expect_exact_cover_and_continuity(const Image2& im, bool exactly_continuous = true) {
  FT sum = 0;
  for (const auto& p : im.parts) {
    ASSERT_GE(p.ring.size(), 3u);
    for (std::size_t i = 0; i < p.ring.size(); ++i) {
      ASSERT_EQ(CGAL::orientation(p.ring[i], p.ring[(i + 1) % p.ring.size()],
                                  p.ring[(i + 2) % p.ring.size()]),
                CGAL::LEFT_TURN);
      ASSERT_TRUE(contains_closed(im.domain, p.ring[i]));
    }
    sum += area2(p.ring);
  }
  EXPECT_EQ(sum, area2(im.domain));
  auto a_of = [](const LabelledConvex2& p, const Point2E& x) { return p.offset ? (*p.offset)(x) : FT(0); };
  for (const auto& p : im.parts)
    for (const auto& v : p.ring) {
      const FT av = a_of(p, v);
      EXPECT_GE(av, 0);
      for (const auto& q : im.parts)
        if (contains_closed(q.ring, v)) {
          if (exactly_continuous) {
            EXPECT_EQ(a_of(q, v), av);
          } else {
            const double d = CGAL::to_double(av);
            EXPECT_NEAR(CGAL::to_double(a_of(q, v)), d, 1e-12 * std::max(1.0, d));
          }
        }
    }
}

std::map<Label, FT> area_by_label(const Image2& im, bool inside_k) {
  // Not m[label] += ...: a default-constructed FT (Lazy_exact_nt) has exact value 0 but, in
  // a build without CGAL assertions, an uninitialised interval, so sums of it compared
  // wrongly depending on the heap (these tests failed in some binaries, e.g. 758 vs 750).
  std::map<Label, FT> m;
  for (const auto& p : im.parts)
    if (p.offset.has_value() != inside_k) m.try_emplace(p.label, FT(0)).first->second += area2(p.ring);
  return m;
}

Ring2E square_e(double r) { return {{-r, -r}, {r, -r}, {r, r}, {-r, r}}; }

// ---------- tests ----------

TEST(BuildPieces, BoxFacesComeFirstWithDistanceToTheFace) {
  sections::SectionSet set;
  set.sections.push_back(plane_z0());
  const auto box = cube(10);
  const auto pieces = build_pieces(set, box, {}).pieces;
  ASSERT_GE(pieces.size(), 6u);
  const K::Point_3 y(1, -3, 7);
  const double want[6] = {11, 9, 7, 13, 17, 3};
  for (int i = 0; i < 6; ++i) {
    EXPECT_EQ(pieces[std::size_t(i)].section, -(i + 1));
    EXPECT_EQ(pieces[std::size_t(i)].label, 0);
    EXPECT_TRUE(pieces[std::size_t(i)].bounds.empty());
    EXPECT_EQ(pieces[std::size_t(i)].tau_grad * (y - CGAL::ORIGIN) + pieces[std::size_t(i)].tau_const,
              FT(want[i]));
  }
  // An empty full section is label 0 everywhere: one convex part (the square), two pieces.
  EXPECT_EQ(pieces.size(), 8u);
}

TEST(BuildPieces, FullSectionWithManyLabelsGivesTwoPiecesAndALabelledExtendedImage) {
  auto s = plane_z0();
  for (int i = 0; i < 15; ++i) s.regions.push_back({i + 1, {ngon({-8.0 + i, 0}, 0.4, 12), {}}});
  sections::SectionSet set;
  set.sections.push_back(s);
  const FrontPieces fp = build_pieces(set, cube(10), {});
  EXPECT_EQ(fp.pieces.size(), 6u + 2u);
  ASSERT_EQ(fp.images.size(), 1u);
  EXPECT_GE(fp.images[0].polygons.size(), 15u * 2u);
  EXPECT_EQ(fp.images[0].label_at(K::Point_3(-8 + 3, 0, 4)), 4);
  EXPECT_EQ(fp.images[0].label_at(K::Point_3(-8 + 3.5, 0, -2)), 0);
  // The index returns every polygon whose box meets the query, exactly those.
  const double lo[2] = {-8.1, -0.1}, hi[2] = {-7.9, 0.1};
  for (int k : fp.images[0].candidates(lo, hi)) {
    const auto& p = fp.images[0].polygons[std::size_t(k)];
    EXPECT_TRUE(p.lo[0] <= hi[0] && lo[0] <= p.hi[0] && p.lo[1] <= hi[1] && lo[1] <= p.hi[1]);
  }
}

TEST(BuildPieces, FullSectionWithOneDiskMatchesTheDirectEvaluator) {
  sections::SectionSet set;
  auto s = plane_z0();
  s.regions.push_back({3, {ngon({1, 2}, 5, 32), {}}});
  set.sections.push_back(s);
  const auto [labels, taus] = compare_with_reference(set, cube(10), 0.5, 1500, 1);
  EXPECT_GT(labels, 1000);
  EXPECT_GT(taus, 1000);
}

TEST(BuildPieces, TiltedFullSectionWithAnAnnulusMatchesTheDirectEvaluator) {
  sections::SectionSet set;
  sections::Section s;
  s.id = "tilted";
  s.origin = {0.5, -1, 2};
  s.u = {1, 0, 0};
  s.v = {0, 0.6, 0.8};
  Polygon2WithHoles ring{ngon({0, 0}, 6, 24), {ngon({0.5, 0}, 2, 12)}};
  std::reverse(ring.holes[0].begin(), ring.holes[0].end());
  s.regions.push_back({2, ring});
  s.regions.push_back({5, {ngon({0.5, 0}, 2, 12), {}}});  // fills the hole exactly
  set.sections.push_back(s);
  const auto [labels, taus] = compare_with_reference(set, cube(10), 0.5, 1500, 2);
  EXPECT_GT(labels, 800);
  EXPECT_GT(taus, 800);
}

TEST(BuildPieces, FullSectionImageAreasAreExactPerLabel) {
  auto s = plane_z0();
  const Ring2 sq{{-2, -1}, {3, -1}, {3, 4}, {-2, 4}};
  s.regions.push_back({1, {sq, {}}});
  const Image2 im = image_2d(s, square_e(10));
  expect_exact_cover_and_continuity(im);
  auto m = area_by_label(im, true);
  EXPECT_EQ(m[1], FT(2 * 25));
  EXPECT_EQ(m[0], FT(2 * (400 - 25)));
}

sections::Section partial(const Ring2& known) {
  auto s = plane_z0();
  s.known = std::vector<Polygon2WithHoles>{{known, {}}};
  return s;
}

TEST(BuildPieces, ConvexPartialSquareMatchesTheDirectEvaluatorForBothSpeeds) {
  // Region touching the known boundary: label changes at (0, +-4), inside the top and
  // bottom edges, so those edges extrude two strips each.
  auto s = partial({{-4, -4}, {4, -4}, {4, 4}, {-4, 4}});
  s.regions.push_back({1, {{{0, -4}, {4, -4}, {4, 4}, {0, 4}}, {}}});
  sections::SectionSet set;
  set.sections.push_back(s);
  for (double w : {1.0, 0.5}) {
    const auto [labels, taus] = compare_with_reference(set, cube(10), w, 1500, 3);
    EXPECT_GT(labels, 1000) << "w=" << w;
  }
  const Image2 im = image_2d(s, square_e(10));
  expect_exact_cover_and_continuity(im);
  auto in = area_by_label(im, true);
  EXPECT_EQ(in[1], FT(2 * 32));
  EXPECT_EQ(in[0], FT(2 * 32));
  // Outside K: label 1 beyond x >= 0 edges: exact areas of the strips within D = [-10,10]^2.
  auto out = area_by_label(im, false);
  EXPECT_EQ(out[1] + out[0], FT(2 * (400 - 64)));
  EXPECT_EQ(out[1], out[0]);  // symmetric image
}

TEST(BuildPieces, HalfPlaneKnownRegionBeyondTheBoxMatchesTheDirectEvaluator) {
  // K extends beyond the box on three sides: within D it is the half plane s <= 1.
  auto s = partial({{-100, -100}, {1, -100}, {1, 100}, {-100, 100}});
  s.regions.push_back({4, {ngon({-3, 0}, 3, 16), {}}});
  s.regions.push_back({2, {{{-2, 3}, {1, 3}, {1, 6}, {-2, 6}}, {}}});  // touches K's edge
  sections::SectionSet set;
  set.sections.push_back(s);
  const auto [labels, taus] = compare_with_reference(set, cube(10), 0.5, 1500, 4);
  EXPECT_GT(labels, 1000);
  expect_exact_cover_and_continuity(image_2d(s, square_e(10)));
}

TEST(BuildPieces, FanWithLabelChangeExactlyAtAKnownVertexMatchesTheDirectEvaluator) {
  // Ultrasound-like fan: apex (0, 6), arc of radius 12 below it. A region has a vertex
  // exactly at the apex and crosses the arc (it is clipped to K there).
  Ring2 fan{{0, 6}};
  for (int i = 0; i <= 8; ++i) {
    const double a = -M_PI / 2 + 0.6 * (i - 4) / 4.0;
    fan.push_back({12 * std::cos(a), 6 + 12 * std::sin(a)});
  }
  auto s = partial(fan);
  ASSERT_GT(signed_area(fan), 0);
  s.regions.push_back({7, {{{0, 6}, {-1, -9}, {3, -9}}, {}}});
  sections::SectionSet set;
  set.sections.push_back(s);
  for (double w : {1.0, 0.5}) {
    const auto [labels, taus] = compare_with_reference(set, cube(10), w, 1500, 5);
    EXPECT_GT(labels, 1000) << "w=" << w;
  }
  expect_exact_cover_and_continuity(image_2d(s, square_e(10)));
}

TEST(BuildPieces, ConvexPartialSectionPieceCountIsLinearInEdgesAndStrips) {
  // Convex 40-gon K, one disk crossing its boundary (2 label changes -> 2 extra strips).
  auto s = partial(ngon({0, 0}, 6, 40));
  s.regions.push_back({1, {ngon({5, 0}, 2, 16), {}}});
  sections::SectionSet set;
  set.sections.push_back(s);
  const auto fp = build_pieces(set, cube(10), {});
  const Image2 im = image_2d(s, square_e(10));
  std::size_t inside = 0, outside = 0;
  for (const auto& p : im.parts) (p.offset ? outside : inside)++;
  std::cout << "[counts] 40-gon K + crossing disk: " << inside << " image parts, " << outside
            << " exterior parts, " << fp.pieces.size() - 6 << " pieces\n";
  // Pieces ignore labels. tau = max(h, -h, a_e/w) is a maximum of m + 2 affine functions
  // (DESIGN.md §3): one piece where h is the maximum (over K and every face), one for -h,
  // one wedge { |h| <= a_e/w } per exterior face (one face per edge).
  EXPECT_EQ(fp.pieces.size() - 6, 2u + 40u);
  EXPECT_EQ(fp.images[0].polygons.size(), inside + outside);
  EXPECT_LE(outside, 40u + 2u);
  EXPECT_GE(outside, 40u);  // every edge's face meets D here
}

/// a(p) of the extended image at p, from the part containing p (all containing parts agree).
double offset_at(const Image2& im, const Point2E& p) {
  std::optional<FT> a;
  for (const auto& q : im.parts)
    if (contains_closed(q.ring, p)) {
      const FT v = q.offset ? (*q.offset)(p) : FT(0);
      if (a) {
        EXPECT_EQ(*a, v);
      }
      a = v;
    }
  EXPECT_TRUE(a.has_value());
  return a ? CGAL::to_double(*a) : -1;
}

/// 3D: every sampled point of the box over D is in >= 1 piece, in <= 1 piece's interior,
/// and on K's prism tau = |h| (the section wins with time 0 on its known region).
void expect_3d_cover(const sections::Section& s, const ResolvedBox& box, unsigned seed) {
  sections::SectionSet set;
  set.sections.push_back(s);
  const auto pieces = build_pieces(set, box, {});
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> U(-box.box.max.x, box.box.max.x);
  for (int k = 0; k < 600; ++k) {
    const Point3 y{U(rng), U(rng), U(rng)};
    const Hit hit = evaluate(pieces, 0, K::Point_3(y.x, y.y, y.z));
    EXPECT_GE(hit.closed, 1);
    EXPECT_LE(hit.open, 1);
    EXPECT_GE(CGAL::to_double(hit.tau), std::abs(y.z) - 1e-12);
  }
}

TEST(BuildPieces, NonconvexPartialWithAHoleHasExactSkeletonOffsetsAndCoversTheBox) {
  // L-shaped K = [-6,6]^2 minus the quadrant [0,6]x[0,6], with a square hole [-4,-2]^2;
  // a region crosses the hole boundary and one touches the notch.
  Ring2 L{{-6, -6}, {6, -6}, {6, 0}, {0, 0}, {0, 6}, {-6, 6}};
  Ring2 hole{{-4, -4}, {-4, -2}, {-2, -2}, {-2, -4}};  // clockwise
  auto s = plane_z0();
  s.known = std::vector<Polygon2WithHoles>{{L, {hole}}};
  s.regions.push_back({1, {{{-5, -5}, {-3, -5}, {-3, -3}, {-5, -3}}, {}}});
  s.regions.push_back({2, {{{-2, 0}, {0, 0}, {0, 3}, {-2, 3}}, {}}});
  const Image2 im = image_2d(s, square_e(10));
  expect_exact_cover_and_continuity(im);
  // Hand-computed mitered offsets: notch diagonal, notch near an edge, hole centre / side,
  // outer convex corner.
  EXPECT_NEAR(offset_at(im, {3, 3}), 3, 1e-12);
  EXPECT_NEAR(offset_at(im, {2, 1}), 1, 1e-12);
  EXPECT_NEAR(offset_at(im, {-3, -3}), 1, 1e-12);
  EXPECT_NEAR(offset_at(im, {-3.5, -3}), 0.5, 1e-12);
  EXPECT_NEAR(offset_at(im, {8, -9}), 3, 1e-12);
  EXPECT_EQ(offset_at(im, {-5, 5}), 0);
  // Labels on K are the image: region areas inside K exact (region 1 minus the hole part).
  auto in = area_by_label(im, true);
  EXPECT_EQ(in[1], FT(2 * 3));
  EXPECT_EQ(in[2], FT(2 * 6));
  expect_3d_cover(s, cube(10), 6);
}

TEST(BuildPieces, TwoKnownPolygonsShareOneExteriorSkeleton) {
  auto s = plane_z0();
  s.known = std::vector<Polygon2WithHoles>{{{{-7, -2}, {-3, -2}, {-3, 2}, {-7, 2}}, {}},
                                           {{{3, -2}, {7, -2}, {7, 2}, {3, 2}}, {}}};
  s.regions.push_back({1, {{{-7, -2}, {-3, -2}, {-3, 2}, {-7, 2}}, {}}});
  const Image2 im = image_2d(s, square_e(10));
  expect_exact_cover_and_continuity(im);
  EXPECT_NEAR(offset_at(im, {0, 0}), 3, 1e-12);    // midway between the two squares
  EXPECT_NEAR(offset_at(im, {-1, 0.5}), 2, 1e-12);  // nearer the left one
  // label of the gap: left half extrudes label 1, right half label 0
  for (const auto& p : im.parts)
    if (p.offset && contains_closed(p.ring, {-1, 0.5})) {
      EXPECT_EQ(p.label, 1);
    }
  expect_3d_cover(s, cube(10), 7);
}

/// The known region of a world-z frame through a volume rotated by 30° about z, as
/// `xsect slice` + `xsect ingest` trace it (pixel staircase, simplified by 0.5 px): many
/// collinear and parallel edges of different lengths, and skeleton vertices where CGAL meets
/// four or more fronts at one point (the rotated 12 x 10 x 8 volume of tests/ingest/
/// slice_test.cpp, sliced `--planes parallel --count 3`).
Ring2 rotated_volume_staircase() {
  return {{3.5, 2.5},   {3.5, 1.5},   {4.5, 1.5},   {4.5, -0.5},  {5.5, -0.5},  {5.5, 0.5},
          {7.5, 0.5},   {7.5, 1.5},   {9.5, 2.5},   {10.5, 2.5},  {10.5, 3.5},  {12.5, 3.5},
          {12.5, 4.5},  {14.5, 4.5},  {14.5, 5.5},  {15.5, 5.5},  {15.5, 6.5},  {13.5, 7.5},
          {13.5, 9.5},  {12.5, 9.5},  {12.5, 11.5}, {10.5, 12.5}, {10.5, 14.5}, {9.5, 14.5},
          {9.5, 13.5},  {7.5, 13.5},  {7.5, 12.5},  {5.5, 11.5},  {4.5, 11.5},  {4.5, 10.5},
          {2.5, 10.5},  {2.5, 9.5},   {0.5, 9.5},   {0.5, 8.5},   {-0.5, 8.5},  {0.5, 6.5},
          {1.5, 6.5},   {2.5, 2.5}};
}

TEST(BuildPieces, StaircaseKnownRegionWithDegreeFourSkeletonVerticesIsExact) {
  // Regression: this K stopped with InternalError "degenerate skeleton vertex: exact offset
  // forms disagree" (pieces_skeleton.cpp) because parallel edges of different lengths had
  // front speeds differing by ~1e-16. The domain is the box cross-section of that run
  // (data box grown by the 16/3 mm section spacing).
  auto s = plane_z0();
  s.known = std::vector<Polygon2WithHoles>{{rotated_volume_staircase(), {}}};
  s.regions.push_back({1, {{{3.5, 2.5}, {9.5, 2.5}, {9.5, 8.5}, {3.5, 8.5}}, {}}});
  const double m = 16.0 / 3.0;
  const Ring2E domain{{-0.5 - m, -0.5 - m}, {15.5 + m, -0.5 - m}, {15.5 + m, 14.5 + m}, {-0.5 - m, 14.5 + m}};
  const Image2 im = image_2d(s, domain);
  expect_exact_cover_and_continuity(im);
  // Mitered offsets by hand: straight below the bottom edge y = -0.5 (x in [4.5, 5.5]) and
  // above the top edge y = 14.5 (x in [9.5, 10.5]); both edges have convex corners at their
  // ends, whose neighbours' fronts move sideways.
  EXPECT_NEAR(offset_at(im, {5, -2}), 1.5, 1e-12);
  EXPECT_NEAR(offset_at(im, {10, 16}), 1.5, 1e-12);
  expect_3d_cover(s, cube(25), 8);
  // The whole reconstruction with that box, checked by the validator.
  sections::SectionSet set;
  set.labels = {{1, "one", {1, 0, 0}}};
  set.box = Box3{{-0.5 - m, -0.5 - m, -m}, {15.5 + m, 14.5 + m, m}};
  set.sections.push_back(s);
  const Reconstruction r = reconstruct(set);
  const eval::ValidationResult v = eval::validate_interface_mesh(r.interfaces, &set);
  for (const auto& i : v.issues) ADD_FAILURE() << i.check << " " << i.where << ": " << i.message;
  for (const auto& d : r.stats.rounding_defects) ADD_FAILURE() << "rounding: " << d;
  EXPECT_GT(r.interfaces.triangles.size(), 0u);
}

TEST(BuildPieces, FanFramesWithNearlyParallelEdgesGiveSimpleExactSkeletonFaces) {
  // Regression: on the sphere phantom's fan frames (default 14 frames, 12 segments),
  // section s07 stopped with CGAL's "Unauthorized intersections of constraints": a skeleton
  // vertex of a frame edge and two nearly (not exactly) parallel K edges whose rounded
  // speeds differ in the last bit has its exact common zero far from CGAL's vertex, and a
  // face folded over. Such vertices are now placed on their best-conditioned bisector
  // (pieces_skeleton.cpp), where a jumps by a rounding-sized amount. D = [-100, 100]^2 holds
  // the sections' data and refitted vertices near it.
  eval::SpherePhantomOptions po;
  po.planes = eval::PlaneFamily::fan;
  po.count = eval::default_plane_count(po.planes);
  po.segments = eval::default_segments(po.planes);
  const sections::SectionSet set = eval::make_sphere_phantom_sections(eval::default_sphere_phantom(), po);
  ASSERT_EQ(set.sections.size(), 14u);
  for (const auto& s : set.sections) {
    SCOPED_TRACE(s.id);
    expect_exact_cover_and_continuity(image_2d(s, square_e(100)), false);
  }
}

/// The same exact pieces and images, field by field (exact coefficients, not just the same
/// planes), in the same order.
void expect_identical(const FrontPieces& a, const FrontPieces& b) {
  ASSERT_EQ(a.pieces.size(), b.pieces.size());
  for (std::size_t i = 0; i < a.pieces.size(); ++i) {
    SCOPED_TRACE("piece " + std::to_string(i));
    const Piece &p = a.pieces[i], &q = b.pieces[i];
    EXPECT_EQ(p.section, q.section);
    EXPECT_EQ(p.label, q.label);
    ASSERT_EQ(p.bounds.size(), q.bounds.size());
    for (std::size_t k = 0; k < p.bounds.size(); ++k)
      EXPECT_TRUE(p.bounds[k].a() == q.bounds[k].a() && p.bounds[k].b() == q.bounds[k].b() &&
                  p.bounds[k].c() == q.bounds[k].c() && p.bounds[k].d() == q.bounds[k].d());
    EXPECT_TRUE(p.tau_grad == q.tau_grad && p.tau_const == q.tau_const);
    EXPECT_EQ(p.bbox, q.bbox);
  }
  ASSERT_EQ(a.images.size(), b.images.size());
  for (std::size_t i = 0; i < a.images.size(); ++i) {
    SCOPED_TRACE("image " + std::to_string(i));
    const ExtendedImage &x = a.images[i], &y = b.images[i];
    EXPECT_EQ(x.section, y.section);
    EXPECT_TRUE(x.plane == y.plane && x.s_grad == y.s_grad && x.t_grad == y.t_grad &&
                x.s_const == y.s_const && x.t_const == y.t_const);
    EXPECT_TRUE(x.contour_vertices == y.contour_vertices);
    ASSERT_EQ(x.polygons.size(), y.polygons.size());
    for (std::size_t k = 0; k < x.polygons.size(); ++k) {
      const ImagePolygon &P = x.polygons[k], &Q = y.polygons[k];
      EXPECT_EQ(P.label, Q.label);
      EXPECT_TRUE(P.ring == Q.ring);
      ASSERT_EQ(P.prism.size(), Q.prism.size());
      for (std::size_t e = 0; e < P.prism.size(); ++e)
        EXPECT_TRUE(P.prism[e].a() == Q.prism[e].a() && P.prism[e].b() == Q.prism[e].b() &&
                    P.prism[e].c() == Q.prism[e].c() && P.prism[e].d() == Q.prism[e].d());
      EXPECT_TRUE(P.lo[0] == Q.lo[0] && P.lo[1] == Q.lo[1] && P.hi[0] == Q.hi[0] && P.hi[1] == Q.hi[1]);
    }
    EXPECT_EQ(x.bins, y.bins);
  }
}

TEST(BuildPieces, SectionsBuiltInParallelGiveTheSamePiecesAndImagesAsSerially) {
  // The sections run on the pool (build_pieces): 14 partial fan frames, and 3 full planes
  // (fewer sections than parallel_for would split), for 1, 2 and 5 threads.
  eval::SpherePhantomOptions po;
  for (auto family : {eval::PlaneFamily::fan, eval::PlaneFamily::orthogonal}) {
    po.planes = family;
    po.count = eval::default_plane_count(family);
    po.segments = eval::default_segments(family);
    const sections::SectionSet set = eval::make_sphere_phantom_sections(eval::default_sphere_phantom(), po);
    const ResolvedBox box = resolve_box(set);
    ReconstructOptions opt;
    opt.threads = 1;
    const FrontPieces serial = build_pieces(set, box, opt);
    for (int threads : {2, 5}) {
      SCOPED_TRACE(eval::to_string(family) + ", threads " + std::to_string(threads));
      opt.threads = threads;
      expect_identical(serial, build_pieces(set, box, opt));
    }
  }
}

TEST(BuildPieces, TheFirstBadSectionInInputOrderIsReportedWhateverTheThreads) {
  // Sections 1 and 2 both have overlapping regions; section 2 has more vertices, so it is
  // started first. The error must still name section 1.
  auto ok = plane_z0();
  ok.id = "ok";
  ok.regions.push_back({1, {ngon({0, 0}, 1, 5), {}}});
  auto bad1 = plane_z0();
  bad1.id = "bad1";
  bad1.origin = {0, 0, 1};
  bad1.regions.push_back({1, {{{0, 0}, {2, 0}, {2, 2}, {0, 2}}, {}}});
  bad1.regions.push_back({2, {{{1, 1}, {3, 1}, {3, 3}, {1, 3}}, {}}});
  auto bad2 = plane_z0();
  bad2.id = "bad2";
  bad2.origin = {0, 0, 2};
  bad2.regions.push_back({1, {ngon({0, 0}, 2, 40), {}}});
  bad2.regions.push_back({2, {ngon({0.5, 0}, 2, 40), {}}});
  sections::SectionSet set;
  set.sections = {ok, bad1, bad2};
  for (int threads : {1, 2, 3}) {
    SCOPED_TRACE("threads " + std::to_string(threads));
    ReconstructOptions opt;
    opt.threads = threads;
    try {
      build_pieces(set, cube(5), opt);
      ADD_FAILURE() << "no error";
    } catch (const InputError& e) {
      EXPECT_EQ(e.section_id, std::optional<std::string>("bad1"));
    }
  }
}

TEST(BuildPieces, RejectsNonPositiveExtensionSpeed) {
  sections::SectionSet set;
  set.sections.push_back(plane_z0());
  ReconstructOptions opt;
  opt.extension_speed = 1;
  EXPECT_NO_THROW(build_pieces(set, cube(1), opt));
  opt.extension_speed = 0;
  EXPECT_THROW(build_pieces(set, cube(1), opt), InputError);
}

TEST(BuildPieces, OverlappingRegionsAreAnInputErrorNamingTheSection) {
  auto s = plane_z0();
  s.regions.push_back({1, {{{0, 0}, {2, 0}, {2, 2}, {0, 2}}, {}}});
  s.regions.push_back({2, {{{1, 1}, {3, 1}, {3, 3}, {1, 3}}, {}}});
  sections::SectionSet set;
  set.sections.push_back(s);
  try {
    build_pieces(set, cube(5), {});
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_EQ(e.section_id, std::optional<std::string>("q"));
    EXPECT_EQ(e.field, "regions");
  }
}

TEST(BuildPieces, AbdomenSectionsTakeWellUnderASecondEach) {
  const std::string path = std::string(XSECT_SHARED_DATA) + "/contours_csl/Abdomen.csl";
  sections::SectionSet set;
  try {
    set = sections::read_csl(path);
  } catch (const std::exception& e) {
    GTEST_SKIP() << "cannot read " << path << ": " << e.what();
  }
  const ResolvedBox box = resolve_box(set);
  double worst = 0;
  std::size_t worst_v = 0, total = 0;
  for (std::size_t i = 0; i < set.sections.size(); ++i) {
    sections::SectionSet one;
    one.sections.push_back(set.sections[i]);
    const auto t0 = std::chrono::steady_clock::now();
    const auto pieces = build_pieces(one, box, {}).pieces;
    const double sec = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    total += pieces.size() - 6;
    if (sec > worst) worst = sec, worst_v = sections::count_vertices(set.sections[i]);
  }
  std::cout << "[abdomen] " << set.sections.size() << " sections, " << total
            << " pieces, slowest section " << worst << " s (" << worst_v << " vertices)\n";
  EXPECT_LT(worst, 1.0);
}

}  // namespace
}  // namespace xsect::core::internal
