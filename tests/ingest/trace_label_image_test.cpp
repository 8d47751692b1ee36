// Pixel-edge tracing on small synthetic label arrays (no ITK needed).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <random>
#include <set>
#include <string>

#include "xsect/common/errors.h"
#include "xsect/ingest/trace_label_image.h"

using namespace xsect;
using namespace xsect::ingest;

namespace {

/// Rows of characters: '0'..'9' labels, '.' unknown.
LabelImage2D image(const std::vector<std::string>& rows) {
  LabelImage2D im;
  im.height = int(rows.size());
  im.width = int(rows[0].size());
  bool any_unknown = false;
  for (const auto& r : rows)
    for (char c : r) {
      im.labels.push_back(c == '.' ? 0 : c - '0');
      im.known.push_back(c == '.' ? 0 : 1);
      any_unknown |= c == '.';
    }
  if (!any_unknown) im.known.clear();
  return im;
}

double ring_area(const Ring2& r) { return signed_area(r); }
double poly_area(const Polygon2WithHoles& p) {
  double a = ring_area(p.outer);
  for (const auto& h : p.holes) a += ring_area(h);  // holes are clockwise (negative)
  return a;
}
bool has_vertex(const Ring2& r, Point2 p) { return std::find(r.begin(), r.end(), p) != r.end(); }

using Seg = std::pair<std::pair<double, double>, std::pair<double, double>>;
Seg undirected(Point2 a, Point2 b) {
  auto pa = std::make_pair(a.x, a.y), pb = std::make_pair(b.x, b.y);
  return pa < pb ? Seg{pa, pb} : Seg{pb, pa};
}
void add_ring(const Ring2& r, std::map<Seg, int>& count) {
  for (std::size_t i = 0; i < r.size(); ++i) ++count[undirected(r[i], r[(i + 1) % r.size()])];
}
double orient(std::pair<double, double> a, std::pair<double, double> b, std::pair<double, double> c) {
  const double d = (b.first - a.first) * (c.second - a.second) - (b.second - a.second) * (c.first - a.first);
  return (d > 0) - (d < 0);
}
bool on_seg(std::pair<double, double> a, std::pair<double, double> b, std::pair<double, double> p) {
  return std::min(a.first, b.first) <= p.first && p.first <= std::max(a.first, b.first) &&
         std::min(a.second, b.second) <= p.second && p.second <= std::max(a.second, b.second);
}
/// Distinct segments meet only in a common endpoint, and never overlap. Coordinates are
/// multiples of 0.5 (unit spacing), so double predicates are exact here.
int count_bad_contacts(const std::vector<Seg>& segs) {
  int bad = 0;
  for (std::size_t i = 0; i < segs.size(); ++i)
    for (std::size_t j = i + 1; j < segs.size(); ++j) {
      auto [a, b] = segs[i];
      auto [c, d] = segs[j];
      const int shared = (a == c) + (a == d) + (b == c) + (b == d);
      const double o1 = orient(a, b, c), o2 = orient(a, b, d), o3 = orient(c, d, a), o4 = orient(c, d, b);
      if (shared == 0) {
        const bool meet = (o1 * o2 < 0 && o3 * o4 < 0) || (o1 == 0 && on_seg(a, b, c)) ||
                          (o2 == 0 && on_seg(a, b, d)) || (o3 == 0 && on_seg(c, d, a)) ||
                          (o4 == 0 && on_seg(c, d, b));
        bad += meet;
      } else if (shared == 1) {
        auto q = (a == c || a == d) ? a : b;
        auto p1 = q == a ? b : a;
        auto p2 = q == c ? d : c;
        const double dotp = (p1.first - q.first) * (p2.first - q.first) + (p1.second - q.second) * (p2.second - q.second);
        bad += orient(p1, q, p2) == 0 && dotp > 0;
      } else {
        ++bad;
      }
    }
  return bad;
}

/// Exact sharing: every region edge is used by exactly two rings (two regions, or one
/// region and the known boundary); known edges by exactly one region. Also areas add up,
/// no two distinct segments touch, outer rings are CCW and holes CW.
void expect_consistent_partition(const TracedImage& t, bool no_background) {
  std::map<Seg, int> reg, known;
  double known_area = 0, region_area = 0;
  for (const auto& k : t.known) {
    add_ring(k.outer, known);
    for (const auto& h : k.holes) add_ring(h, known);
    known_area += poly_area(k);
    EXPECT_GT(ring_area(k.outer), 0);
    for (const auto& h : k.holes) EXPECT_LT(ring_area(h), 0);
  }
  for (const auto& r : t.regions) {
    add_ring(r.shape.outer, reg);
    for (const auto& h : r.shape.holes) add_ring(h, reg);
    region_area += poly_area(r.shape);
    EXPECT_GT(ring_area(r.shape.outer), 0);
    for (const auto& h : r.shape.holes) EXPECT_LT(ring_area(h), 0);
  }
  std::set<Seg> all;
  for (auto& [s, n] : known) {
    EXPECT_EQ(n, 1);
    all.insert(s);
  }
  for (auto& [s, n] : reg) {
    all.insert(s);
    if (no_background) EXPECT_EQ(n + (known.count(s) ? 1 : 0), 2);
    else EXPECT_LE(n, 2);
  }
  if (no_background) {
    for (auto& [s, n] : known) EXPECT_EQ(reg.count(s), 1u);
    EXPECT_DOUBLE_EQ(region_area, known_area);
  }
  EXPECT_EQ(count_bad_contacts({all.begin(), all.end()}), 0);
}

}  // namespace

TEST(TraceLabelImage, TwoAdjacentSquaresShareTheirBoundaryExactly) {
  const auto t = trace_label_image(image({"1122", "1122"}));
  ASSERT_EQ(t.regions.size(), 2u);
  ASSERT_EQ(t.known.size(), 1u);
  for (const auto& r : t.regions) {
    EXPECT_EQ(r.shape.outer.size(), 4u) << "straight pixel runs are simplified away";
    EXPECT_TRUE(r.shape.holes.empty());
    EXPECT_TRUE(has_vertex(r.shape.outer, {1.5, -0.5}));
    EXPECT_TRUE(has_vertex(r.shape.outer, {1.5, 1.5}));
    EXPECT_DOUBLE_EQ(poly_area(r.shape), 4.0);
  }
  EXPECT_EQ(t.regions[0].label, 1);
  EXPECT_EQ(t.regions[1].label, 2);
  EXPECT_DOUBLE_EQ(poly_area(t.known[0]), 8.0);
  EXPECT_TRUE(has_vertex(t.known[0].outer, {1.5, -0.5}));
  expect_consistent_partition(t, true);
}

TEST(TraceLabelImage, RingWithHoleGivesOnePolygonWithOneClockwiseHole) {
  const auto t = trace_label_image(image({"11111", "11111", "11011", "11111", "11111"}), {},
                                   {0.5, 0});
  ASSERT_EQ(t.regions.size(), 1u);
  const auto& p = t.regions[0].shape;
  ASSERT_EQ(p.holes.size(), 1u);
  EXPECT_DOUBLE_EQ(ring_area(p.outer), 25.0);
  EXPECT_DOUBLE_EQ(ring_area(p.holes[0]), -1.0);
  EXPECT_TRUE(has_vertex(p.holes[0], {1.5, 1.5}));
}

TEST(TraceLabelImage, CheckerboardConnectsTheSmallerLabelAcrossTheCorner) {
  TraceOptions o;
  o.min_island_px = 0;
  o.simplify_px = 0;  // exact pixel-edge areas
  const auto t = trace_label_image(image({"12", "21"}), {}, o);
  EXPECT_EQ(t.stats.bridges, 1u);
  int ones = 0, twos = 0;
  for (const auto& r : t.regions) {
    if (r.label == 1) {
      ++ones;
      EXPECT_DOUBLE_EQ(poly_area(r.shape), 2.25);  // two pixels + two corner triangles of 1/8
    } else {
      ++twos;
      EXPECT_DOUBLE_EQ(poly_area(r.shape), 0.875);
    }
  }
  EXPECT_EQ(ones, 1);
  EXPECT_EQ(twos, 2);
  expect_consistent_partition(t, true);
  // Swapped values: label 1 is still the connected one.
  const auto s = trace_label_image(image({"21", "12"}), {}, o);
  EXPECT_EQ(std::count_if(s.regions.begin(), s.regions.end(),
                          [](const sections::Region& r) { return r.label == 1; }),
            1);
}

TEST(TraceLabelImage, KnownPixelsConnectAcrossAnUnknownCheckerboardCorner) {
  TraceOptions o;
  o.min_island_px = 0;
  const auto t = trace_label_image(image({"1.", ".1"}), {}, o);
  EXPECT_EQ(t.known.size(), 1u);
  EXPECT_EQ(t.regions.size(), 1u);
  expect_consistent_partition(t, true);
}

TEST(TraceLabelImage, ThreeLabelTJunctionIsAVertexOfAllThreeRegions) {
  const auto t = trace_label_image(image({"1111", "1111", "2233", "2233"}));
  ASSERT_EQ(t.regions.size(), 3u);
  for (const auto& r : t.regions) EXPECT_TRUE(has_vertex(r.shape.outer, {1.5, 1.5})) << r.label;
  EXPECT_GE(t.stats.junctions, 1u);
  expect_consistent_partition(t, true);
}

TEST(TraceLabelImage, MapsLatticeCornersToMillimetresWithTheSpacing) {
  const auto t = trace_label_image(image({"11", "11", "11"}), {0.5, 2.0});
  ASSERT_EQ(t.regions.size(), 1u);
  const auto& o = t.regions[0].shape.outer;
  EXPECT_TRUE(has_vertex(o, {-0.25, -1.0}));  // corner (-0.5, -0.5) px
  EXPECT_TRUE(has_vertex(o, {0.75, 5.0}));    // corner (1.5, 2.5) px
}

TEST(TraceLabelImage, MaskHoleBecomesAHoleOfTheKnownRegion) {
  TraceOptions o;
  o.simplify_known_px = 0.5;  // pixel-exact here (the default 1 px may cut a 2-pixel hole's corner)
  const auto t = trace_label_image(image({"0000", "0..0", "0000"}), {}, o);
  ASSERT_EQ(t.known.size(), 1u);
  EXPECT_EQ(t.known[0].holes.size(), 1u);
  EXPECT_DOUBLE_EQ(poly_area(t.known[0]), 10.0);
  EXPECT_TRUE(t.regions.empty()) << "label 0 is implied by the known region";
}

TEST(TraceLabelImage, SmallIslandsAreMergedAndReportedNeverSilentlyLost) {
  std::vector<std::string> rows(8, "00000000");
  rows[3][4] = '3';
  rows[5][1] = rows[5][2] = '0';
  const auto t = trace_label_image(image(rows));  // default: islands < 4 px merged
  EXPECT_TRUE(t.regions.empty());
  ASSERT_EQ(t.islands.size(), 1u);
  EXPECT_EQ(t.islands[0].label, 3);
  EXPECT_EQ(t.islands[0].into, 0);
  EXPECT_EQ(t.islands[0].pixels, 1u);
  const std::string text = describe(t.islands[0]);
  EXPECT_NE(text.find("label 3 (1 px, 1.00 mm²"), std::string::npos) << text;
  EXPECT_NE(text.find("pixel (4.0, 3.0)"), std::string::npos) << text;
  EXPECT_EQ(t.stats.islands_merged, 1u);
  TraceOptions keep;
  keep.min_island_px = 0;
  const auto k = trace_label_image(image(rows), {}, keep);
  ASSERT_EQ(k.regions.size(), 1u);
  EXPECT_TRUE(k.islands.empty());
}

TEST(TraceLabelImage, CoarseSimplificationOfThinStaircasesIsRefinedInsteadOfCrossing) {
  // Diagonal bands one pixel wide: a 3-pixel tolerance would make neighbouring chains cross.
  std::vector<std::string> rows;
  for (int r = 0; r < 24; ++r) {
    std::string s;
    for (int c = 0; c < 24; ++c) s += char('1' + ((c + r) / 1 % 3));
    rows.push_back(s);
  }
  TraceOptions o;
  o.simplify_px = 3.0;
  o.min_island_px = 0;
  const auto t = trace_label_image(image(rows), {}, o);
  EXPECT_GT(t.stats.refinements, 0u);
  expect_consistent_partition(t, true);
}

TEST(TraceLabelImage, SimplificationNeverMakesChainsCrossOnRandomImages) {
  std::mt19937 rng(12345);
  for (int trial = 0; trial < 30; ++trial) {
    const int w = 8 + int(rng() % 20), h = 8 + int(rng() % 20);
    LabelImage2D im;
    im.width = w, im.height = h;
    // Blocky random field: a few random discs of labels over a random background.
    im.labels.assign(std::size_t(w) * h, 1);
    im.known.assign(std::size_t(w) * h, 1);
    const int discs = 3 + int(rng() % 8);
    for (int d = 0; d < discs; ++d) {
      const double cx = rng() % w, cy = rng() % h, rad = 1 + rng() % 6;
      const int lab = 1 + int(rng() % 4);
      const bool hole = rng() % 5 == 0;
      for (int r = 0; r < h; ++r)
        for (int c = 0; c < w; ++c)
          if ((c - cx) * (c - cx) + (r - cy) * (r - cy) <= rad * rad) {
            if (hole) im.known[std::size_t(r) * w + c] = 0;
            else im.labels[std::size_t(r) * w + c] = lab;
          }
    }
    for (int k = 0; k < w * h / 10; ++k) im.labels[rng() % im.labels.size()] = 1 + int(rng() % 4);
    TraceOptions o;
    o.simplify_px = std::vector<double>{0.5, 1.0, 2.5, 6.0}[trial % 4];
    o.min_island_px = int(rng() % 3);
    SCOPED_TRACE("trial " + std::to_string(trial));
    const auto t = trace_label_image(im, {}, o);
    expect_consistent_partition(t, true);
  }
}

TEST(TraceLabelImage, RejectsNegativeLabelsAndMismatchedMasks) {
  auto im = image({"11", "11"});
  EXPECT_NO_THROW(trace_label_image(im));
  im.labels[3] = -2;
  EXPECT_THROW(trace_label_image(im), InputError);
  auto m = image({"11", "11"});
  m.known.assign(3, 1);
  EXPECT_THROW(trace_label_image(m), InputError);
}

TEST(TraceLabelImage, SimplifyKnownDropsTheNotchesOfASlantedMaskEdgeOnlyThere) {
  // A slanted mask edge (known where 3c < 2r + 20, like a fan's side) and a label square
  // well inside it: the known region's boundary is a staircase of one-pixel notches.
  LabelImage2D im;
  im.width = 60, im.height = 60;
  im.labels.assign(3600, 0);
  im.known.assign(3600, 0);
  for (int r = 0; r < 60; ++r)
    for (int c = 0; c < 60; ++c) {
      im.known[std::size_t(r) * 60 + c] = 3 * c < 2 * r + 20 ? 1 : 0;
      if (c >= 3 && c < 9 && r >= 40 && r < 50) im.labels[std::size_t(r) * 60 + c] = 1;
    }
  auto ring_vertices = [](const std::vector<Polygon2WithHoles>& ps) {
    std::size_t n = 0;
    for (const auto& p : ps) n += p.outer.size();
    return n;
  };
  TraceOptions half;
  half.min_island_px = 0;
  half.simplify_known_px = 0.5;
  TraceOptions one = half;
  one.simplify_known_px = 1.0;
  const TracedImage a = trace_label_image(im, {}, half), b = trace_label_image(im, {}, one);
  ASSERT_EQ(a.known.size(), 1u);
  ASSERT_EQ(b.known.size(), 1u);
  // 0.5 px keeps the notches (a digital line's corners lie up to 2/3 px off its chord) ...
  EXPECT_GT(ring_vertices(a.known), 20u);
  // ... 1 px drops most of them (measured 44 -> 18 vertices: the staircase of a 2/3 slope
  // still reaches about 1 px off longer chords).
  EXPECT_LT(2 * ring_vertices(b.known), ring_vertices(a.known));
  // The label square does not touch the unknown pixels: its ring is the same, bit for bit.
  ASSERT_EQ(a.regions.size(), 1u);
  ASSERT_EQ(b.regions.size(), 1u);
  EXPECT_EQ(a.regions[0].shape.outer, b.regions[0].shape.outer);
  // The known area moves by less than the tolerance times the edge length (62 px long).
  EXPECT_NEAR(poly_area(b.known[0]), poly_area(a.known[0]), 1.0 * 62);
  // A non-finite tolerance is refused; a negative one (the default) means twice --simplify.
  one.simplify_known_px = std::nan("");
  EXPECT_THROW(trace_label_image(im, {}, one), InputError);
  one.simplify_known_px = -1;
  EXPECT_EQ(ring_vertices(trace_label_image(im, {}, one).known), ring_vertices(b.known));
}

TEST(TraceLabelImage, AMaskEdgeCrossingPixelRowsKeepsNoNotchesAtTheDefault) {
  // A fan-like mask: known where c >= r / 3 (a straight edge of slope 3 rows per column,
  // traced as a staircase of one-pixel notches). At the defaults the label chains keep
  // 0.5 px and the known region's boundary 1 px: the edge is one segment, the known ring a
  // quadrilateral.
  LabelImage2D im;
  im.width = 40, im.height = 60;
  for (int r = 0; r < im.height; ++r)
    for (int c = 0; c < im.width; ++c) {
      im.labels.push_back(1);
      im.known.push_back(c >= r / 3 ? 1 : 0);
    }
  TraceOptions fine_opt;
  fine_opt.simplify_known_px = 0.5;
  const auto fine = trace_label_image(im, {}, fine_opt);
  const auto t = trace_label_image(im);
  ASSERT_EQ(t.known.size(), 1u);
  ASSERT_EQ(fine.known.size(), 1u);
  EXPECT_GE(fine.known[0].outer.size(), 20u) << "the staircase's notches at 0.5 px";
  EXPECT_EQ(t.known[0].outer.size(), 4u);
  double pixels = 0;  // within 1 px along the 60-row slanted edge
  for (std::uint8_t k : im.known) pixels += k;
  EXPECT_NEAR(poly_area(t.known[0]), pixels, 60.0);
  expect_consistent_partition(t, true);
  // --simplify 0 keeps every corner on the mask too.
  TraceOptions zero;
  zero.simplify_px = 0;
  EXPECT_GT(trace_label_image(im, {}, zero).known[0].outer.size(), fine.known[0].outer.size());
}
