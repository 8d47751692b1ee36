// meshing::find_soup_defects against an independent oracle: the exact intersection set of
// every triangle pair (CGAL::intersection on Epeck) compared with what the pair shares. The
// soups are built from a few points on a small lattice, so that coplanar neighbours, touching
// edges, collinear vertices and triangles perpendicular to the coordinate axes (the cases the
// projection filters of soup_defects.cpp must hand on to the 3D tests) are common.
#include <gtest/gtest.h>

#include <CGAL/Exact_predicates_exact_constructions_kernel.h>
#include <CGAL/intersections.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <optional>
#include <set>
#include <utility>
#include <vector>

#include "../common/lcg.h"
#include "xsect/meshing/soup_defects.h"

namespace {

using xsect::Point3;
using xsect::meshing::Tri;
using EK = CGAL::Epeck;

/// Do triangles i and j of the soup meet in more than the vertices they share (and the edge
/// between two shared vertices)? Decided from the exact intersection set.
bool oracle_improper(const std::vector<Point3>& v, const Tri& a, const Tri& b) {
  auto P = [&](int k) { return EK::Point_3(v[std::size_t(k)].x, v[std::size_t(k)].y, v[std::size_t(k)].z); };
  std::vector<int> shared;
  for (int x : a)
    if (std::find(b.begin(), b.end(), x) != b.end()) shared.push_back(x);
  if (shared.size() == 3) return true;
  const EK::Triangle_3 ta(P(a[0]), P(a[1]), P(a[2])), tb(P(b[0]), P(b[1]), P(b[2]));
  const auto r = CGAL::intersection(ta, tb);
  if (!r) return false;
  if (shared.empty()) return true;
  if (const auto* p = boost::get<EK::Point_3>(&*r)) {
    return !(shared.size() == 1 ? *p == P(shared[0]) : (*p == P(shared[0]) || *p == P(shared[1])));
  }
  if (const auto* s = boost::get<EK::Segment_3>(&*r)) {
    if (shared.size() != 2) return true;
    const EK::Segment_3 e(P(shared[0]), P(shared[1]));
    return !(*s == e || *s == e.opposite());
  }
  return true;  // a triangle or a polygon: an overlap
}

std::set<std::pair<std::int32_t, std::int32_t>> oracle_pairs(const std::vector<Point3>& v, const std::vector<Tri>& t,
                                                             const std::vector<char>& degenerate) {
  std::set<std::pair<std::int32_t, std::int32_t>> out;
  for (std::size_t i = 0; i < t.size(); ++i)
    for (std::size_t j = i + 1; j < t.size(); ++j)
      if (!degenerate[i] && !degenerate[j] && oracle_improper(v, t[i], t[j]))
        out.emplace(std::int32_t(i), std::int32_t(j));
  return out;
}

/// A random lattice scene: distinct points, a 4 x 4 lattice on one of four planes (z = 1:
/// projections along x and y degenerate; y = 1; oblique; tilted about y) chosen by
/// `scene % 4`, a few lattice points off it, and up to 12 random triangles on them.
struct LatticeScene {
  std::vector<Point3> pts;
  std::vector<Tri> tris;
};
LatticeScene lattice_scene(xsect::test::Lcg& rng, int scene) {
  auto pick = [&](int n) { return std::min(n - 1, int((rng() + 1) / 2 * n)); };
  LatticeScene sc;
  std::set<std::tuple<double, double, double>> seen;
  auto push = [&](double x, double y, double z) {
    if (seen.emplace(x, y, z).second) sc.pts.push_back({x, y, z});
  };
  const int plane = scene % 4;
  for (int k = 0; k < 10; ++k) {
    const double a = pick(4), b = pick(4);
    if (plane == 0) push(a, b, 1);
    else if (plane == 1) push(a, 1, b);
    else if (plane == 2) push(a, b, a + b - 2);
    else push(a, b, 0.5 * a);
  }
  for (int k = 0; k < 3; ++k) push(pick(4), pick(4), pick(4));
  const int n = int(sc.pts.size());
  for (int k = 0; k < 12; ++k) {
    Tri t{pick(n), pick(n), pick(n)};
    if (t[0] == t[1] || t[1] == t[2] || t[0] == t[2]) continue;
    sc.tris.push_back(t);
  }
  return sc;
}

TEST(SoupDefects, AgreeWithExactIntersectionSetsOnDegenerateRandomSoups) {
  xsect::test::Lcg rng{12345};
  std::size_t intersecting = 0, total_pairs = 0;
  for (int scene = 0; scene < 400; ++scene) {
    const auto [pts, tris] = lattice_scene(rng, scene);
    const auto d = xsect::meshing::find_soup_defects(pts, tris);
    const auto expect = oracle_pairs(pts, tris, d.degenerate);
    const std::set<std::pair<std::int32_t, std::int32_t>> got(d.intersecting.begin(), d.intersecting.end());
    ASSERT_EQ(got, expect) << "scene " << scene;
    intersecting += expect.size();
    total_pairs += tris.size() * (tris.size() - 1) / 2;
  }
  // The scenes must exercise both answers (a generator that never overlaps proves nothing).
  EXPECT_GT(intersecting, total_pairs / 20);
  EXPECT_LT(intersecting, total_pairs / 2);
}

TEST(SoupDefects, CrossingPairsAgreeWithExactIntersectionSets) {
  // Two triangles without a shared vertex, each crossing the other's plane (soup_defects.cpp
  // decides these by Devillers and Guigue's signs on the certified filter): random doubles,
  // and in a third of the scenes the second triangle a copy of the first moved by 1e-9 along
  // random directions (near-touching, nearly coplanar: signs the filter cannot certify).
  xsect::test::Lcg rng{2026};
  std::size_t crossing = 0, meeting = 0;
  auto side = [](const std::vector<Point3>& v, int a, int b, int c, int d) {
    auto P = [&](int k) { return EK::Point_3(v[std::size_t(k)].x, v[std::size_t(k)].y, v[std::size_t(k)].z); };
    return int(CGAL::orientation(P(a), P(b), P(c), P(d)));
  };
  auto crosses = [&](const std::vector<Point3>& v, int a, int q) {  // q..q+2 against a's plane
    const int s0 = side(v, a, a + 1, a + 2, q), s1 = side(v, a, a + 1, a + 2, q + 1), s2 = side(v, a, a + 1, a + 2, q + 2);
    return !(s0 == s1 && s1 == s2);
  };
  for (int scene = 0; scene < 3000; ++scene) {
    std::vector<Point3> v(6);
    for (int k = 0; k < 3; ++k) v[std::size_t(k)] = {rng(), rng(), rng()};
    for (int k = 3; k < 6; ++k) {
      const Point3& o = v[std::size_t(k - 3)];
      v[std::size_t(k)] = scene % 3 == 2 ? Point3{o.x + 1e-9 * rng(), o.y + 1e-9 * rng(), o.z + 1e-9 * rng()}
                                         : Point3{rng(), rng(), rng()};
    }
    const std::vector<Tri> t{{0, 1, 2}, {3, 4, 5}};
    const auto d = xsect::meshing::find_soup_defects(v, t);
    if (d.degenerate[0] || d.degenerate[1] || !crosses(v, 0, 3) || !crosses(v, 3, 0)) continue;
    ++crossing;
    const auto expect = oracle_pairs(v, t, d.degenerate);
    const std::set<std::pair<std::int32_t, std::int32_t>> got(d.intersecting.begin(), d.intersecting.end());
    ASSERT_EQ(got, expect) << "scene " << scene;
    meeting += expect.size();
  }
  // Both answers, many times (a generator that never meets proves nothing).
  EXPECT_GT(crossing, 1000u);
  EXPECT_GT(meeting, crossing / 5);
  EXPECT_LT(meeting, crossing * 9 / 10);  // 1,302 of 1,672 (the near copies nearly all meet)
}

TEST(SoupDefects, CoplanarFanAroundAVertexIsCleanAndAFoldIsNot) {
  // Six coplanar triangles around the origin (a planar patch, as the core's output has):
  // none intersect. Folding one onto its neighbour makes exactly the pairs that overlap.
  std::vector<Point3> v{{0, 0, 0}, {2, 0, 0}, {1, 2, 0}, {-1, 2, 0}, {-2, 0, 0}, {-1, -2, 0}, {1, -2, 0}};
  std::vector<Tri> t{{0, 1, 2}, {0, 2, 3}, {0, 3, 4}, {0, 4, 5}, {0, 5, 6}, {0, 6, 1}};
  EXPECT_TRUE(xsect::meshing::find_soup_defects(v, t).intersecting.empty());
  v.push_back({1.5, 1.0, 0});  // inside triangle (0 1 2) ... and (0 6 7) now crosses (0 1 2)
  t[5] = {0, 6, 7};
  const auto d = xsect::meshing::find_soup_defects(v, t);
  const std::vector<char> none(t.size(), 0);
  const auto expect = oracle_pairs(v, t, none);
  EXPECT_FALSE(expect.empty());
  using Pairs = std::set<std::pair<std::int32_t, std::int32_t>>;
  EXPECT_EQ(Pairs(d.intersecting.begin(), d.intersecting.end()), expect);
}

}  // namespace

namespace {

TEST(SoupDefects, AParallelLoopGivesTheSamePairs) {
  // Many candidate pairs (several blocks): lattice triangles, a loop that runs the blocks
  // backwards (any order a thread pool may take).
  xsect::test::Lcg rng{777};
  auto pick = [&](int n) { return std::min(n - 1, int((rng() + 1) / 2 * n)); };
  std::vector<Point3> pts;
  for (int x = 0; x < 6; ++x)
    for (int y = 0; y < 6; ++y)
      for (int z = 0; z < 3; ++z) pts.push_back({double(x), double(y), double(z) * 0.5 + 0.1 * x});
  std::vector<Tri> tris;
  while (tris.size() < 3000) {
    const int a = pick(int(pts.size()));
    const int b = std::min(int(pts.size()) - 1, a + 1 + pick(20)), c = std::min(int(pts.size()) - 1, a + 2 + pick(40));
    if (a != b && b != c && a != c) tris.push_back({a, b, c});
  }
  std::size_t blocks = 0;
  const xsect::meshing::ParallelLoop backwards = [&](std::size_t n, const std::function<void(std::size_t)>& body) {
    blocks = n;
    for (std::size_t i = n; i-- > 0;) body(i);
  };
  const auto serial = xsect::meshing::find_soup_defects(pts, tris);
  const auto parallel = xsect::meshing::find_soup_defects(pts, tris, backwards);
  EXPECT_GT(blocks, 1u);
  EXPECT_FALSE(serial.intersecting.empty());
  EXPECT_EQ(serial.intersecting, parallel.intersecting);
  EXPECT_EQ(serial.degenerate, parallel.degenerate);
}


TEST(SoupDefects, SlabsOfTheParallelSearchFindEveryPairOnce) {
  // Enough boxes for dozens of slabs (about 1,000 boxes each): small lattice triangles along
  // a long row in x, so that most pairs are inside one slab, plus long triangles crossing
  // many slab boundaries and triangles repeated at the same place (equal xmin across a
  // boundary). Compared with the serial search (one box search of all pairs).
  xsect::test::Lcg rng{4242};
  auto pick = [&](int n) { return std::min(n - 1, int((rng() + 1) / 2 * n)); };
  std::vector<Point3> pts;
  for (int x = 0; x < 4000; ++x)
    for (int y = 0; y < 3; ++y)
      for (int z = 0; z < 3; ++z) pts.push_back({0.25 * x, 0.5 * y, 0.5 * z + 0.01 * (x % 3)});
  auto at = [](int x, int y, int z) { return (x * 3 + y) * 3 + z; };
  std::vector<Tri> tris;
  while (tris.size() < 34000) {
    const int x = pick(3997), span = tris.size() % 997 == 0 ? 1 + pick(std::min(2000, 3999 - x)) : 1 + pick(2);
    const Tri t{at(x, pick(3), pick(3)), at(std::min(3999, x + span), pick(3), pick(3)), at(x + pick(2), pick(3), pick(3))};
    if (t[0] != t[1] && t[1] != t[2] && t[0] != t[2]) tris.push_back(t);
    if (tris.size() % 50 == 0) tris.push_back(tris[tris.size() - 1 - std::size_t(pick(10))]);  // a repeat
  }
  std::size_t slabs = 0;
  const xsect::meshing::ParallelLoop backwards = [&](std::size_t n, const std::function<void(std::size_t)>& body) {
    slabs = n;
    for (std::size_t i = n; i-- > 0;) body(i);
  };
  const auto serial = xsect::meshing::find_soup_defects(pts, tris);
  const auto parallel = xsect::meshing::find_soup_defects(pts, tris, backwards);
  EXPECT_GT(slabs, 30u);
  EXPECT_GT(serial.intersecting.size(), 1000u);
  EXPECT_EQ(serial.intersecting, parallel.intersecting);
  EXPECT_EQ(serial.degenerate, parallel.degenerate);
}


TEST(SoupDefects, EqualCoordinateIdsAreGivenInOrderOfFirstOccurrence) {
  const std::vector<Point3> v{{1, 2, 3}, {0, 0, 0}, {1, 2, 3}, {-0.0, 0, -0.0}, {1, 2, 4}, {0, 0, 0}, {1, 2, 3}};
  std::vector<std::size_t> first;
  const std::vector<std::size_t> ids = xsect::meshing::equal_coordinate_ids(v, &first);
  EXPECT_EQ(ids, (std::vector<std::size_t>{0, 1, 0, 1, 2, 1, 0}));  // -0.0 == 0.0
  EXPECT_EQ(first, (std::vector<std::size_t>{0, 1, 4}));
  EXPECT_TRUE(xsect::meshing::equal_coordinate_ids({}).empty());
}

}  // namespace

namespace {

using Pairs = std::set<std::pair<std::int32_t, std::int32_t>>;

/// find_soup_defects_of over every triangle (equal-coordinate identity), as pairs (i < j) and
/// degenerate triangles.
Pairs defects_of_all(const std::vector<Point3>& v, const std::vector<Tri>& t, const std::optional<xsect::Vector3>& e,
                     std::set<std::int32_t>* degenerate = nullptr) {
  std::vector<std::int32_t> all(t.size());
  for (std::size_t i = 0; i < t.size(); ++i) all[i] = std::int32_t(i);
  Pairs out;
  for (auto [i, j] : xsect::meshing::find_soup_defects_of(v, t, all, xsect::meshing::VertexIdentity::equal_coordinates, e)) {
    if (i == j) {
      if (degenerate) degenerate->insert(i);
      continue;
    }
    out.emplace(std::min(i, j), std::max(i, j));
  }
  return out;
}

TEST(SoupDefects, AFilterDirectionNeverChangesTheDefectsFound) {
  // The lattice scenes of the first test, with directions along which whole scenes are flat
  // (the oblique plane's normal (1, 1, -1), the tilted one's (0.5, 0, -1), z): triangles in
  // one plane have the same extent along it, touching triangles touch in it.
  xsect::test::Lcg rng{9876};
  const std::vector<xsect::Vector3> dirs{{1, 1, -1}, {0.5, 0, -1}, {0, 0, 1}, {0.3, -0.7, 0.2}};
  std::size_t found = 0;
  for (int scene = 0; scene < 300; ++scene) {
    const auto [pts, tris] = lattice_scene(rng, scene);
    const auto full = xsect::meshing::find_soup_defects(pts, tris);
    const Pairs expect(full.intersecting.begin(), full.intersecting.end());
    std::set<std::int32_t> deg0;
    ASSERT_EQ(defects_of_all(pts, tris, std::nullopt, &deg0), expect) << "scene " << scene;
    for (const auto& e : dirs) {
      std::set<std::int32_t> deg;
      ASSERT_EQ(defects_of_all(pts, tris, e, &deg), expect) << "scene " << scene << " direction " << e.x << " " << e.y << " " << e.z;
      EXPECT_EQ(deg, deg0);
    }
    found += expect.size();
  }
  EXPECT_GT(found, 300u);
}

TEST(SoupDefects, AFilterDirectionKeepsPairsThatTouchWhereRoundingSeparatesTheirExtents) {
  // Triangle A has its top edge PQ perpendicular to e = (c, c, d) (x + y constant, z
  // constant: P·e = Q·e exactly, coordinates on a 2^-6 grid); triangle B rises from W, the
  // exact midpoint of PQ, so the two touch in W only: a defect. The rounded P·e, Q·e and W·e
  // differ by an ulp in many trials, so extents taken from rounded dot products alone would
  // drop the pair; the filter's outward bound must keep every one.
  xsect::test::Lcg rng{2718};
  auto uni = [&] { return (rng() + 1) / 2; };
  auto grid = [&](double range) { return std::floor(uni() * range * 64) / 64; };
  int separated_by_rounding = 0;
  for (int trial = 0; trial < 2000; ++trial) {
    const double c = 0.05 + uni(), d = 0.05 + uni(), z = grid(50) + 1.0 / 3;
    const double x1 = grid(40), y1 = grid(40), m = 1 + grid(8);
    const Point3 P{x1, y1, z}, Q{x1 + m, y1 - m, z}, W{x1 + m / 2, y1 - m / 2, z};
    const Point3 R{x1 - 1, y1 - 2, z};                         // below along e (c > 0)
    const Point3 B1{W.x + 1, W.y, z + 0.5}, B2{W.x, W.y + 1, z + 0.5};  // above
    const std::vector<Point3> v{P, Q, R, W, B1, B2};
    const std::vector<Tri> t{{0, 1, 2}, {3, 4, 5}};
    const xsect::Vector3 e{c, c, d};
    auto dot_e = [&](const Point3& p) { return p.x * e.x + p.y * e.y + p.z * e.z; };
    if (std::max({dot_e(P), dot_e(Q), dot_e(R)}) < dot_e(W)) ++separated_by_rounding;
    ASSERT_EQ(defects_of_all(v, t, std::nullopt), (Pairs{{0, 1}})) << "trial " << trial;
    ASSERT_EQ(defects_of_all(v, t, e), (Pairs{{0, 1}})) << "trial " << trial;
  }
  EXPECT_GT(separated_by_rounding, 20);  // the case the bound is for does occur
}

}  // namespace

TEST(SoupDefects, FewCandidatesFindTheSamePairsAsTheWholeSearch) {
  // One or two candidates among up to 12 triangles (fewer than a quarter: the search boxes
  // only the triangles reaching the grid cells the candidates cover): exactly the pairs of
  // the whole search that hold a candidate, and the candidates' degeneracies.
  xsect::test::Lcg rng{4242};
  std::size_t found = 0;
  for (int scene = 0; scene < 300; ++scene) {
    const auto [pts, tris] = lattice_scene(rng, scene);
    const auto full = xsect::meshing::find_soup_defects(pts, tris);
    for (std::int32_t c = 0; c < std::int32_t(tris.size()); ++c)
      for (std::int32_t c2 : {c, std::int32_t((c + 5) % std::max<std::size_t>(tris.size(), 1))}) {
        const std::vector<std::int32_t> cand = c == c2 ? std::vector<std::int32_t>{c} : std::vector<std::int32_t>{c, c2};
        Pairs expect;
        for (const auto& [i, j] : full.intersecting)
          if (std::find(cand.begin(), cand.end(), i) != cand.end() || std::find(cand.begin(), cand.end(), j) != cand.end())
            expect.emplace(i, j);
        Pairs got;
        std::set<std::int32_t> deg, deg_expect;
        for (std::int32_t k : cand)
          if (full.degenerate[std::size_t(k)]) deg_expect.insert(k);
        for (auto [i, j] : xsect::meshing::find_soup_defects_of(pts, tris, cand, xsect::meshing::VertexIdentity::equal_coordinates)) {
          if (i == j) deg.insert(i);
          else got.emplace(std::min(i, j), std::max(i, j));
        }
        ASSERT_EQ(got, expect) << "scene " << scene << " candidate " << c << " " << c2;
        ASSERT_EQ(deg, deg_expect) << "scene " << scene;
        found += expect.size();
      }
  }
  EXPECT_GT(found, 300u);  // the scenes must hold pairs
}

namespace {

/// Two stacked height fields on a 1/8 lattice (flat patches, coplanar neighbours, nearly
/// touching sheets), three large triangles across them (cells far larger than the median
/// triangle), on n × n vertices each.
LatticeScene stacked_sheets(xsect::test::Lcg& rng, int n) {
  LatticeScene sc;
  auto lat = [&](double range) { return std::floor((rng() + 1) / 2 * range * 8) / 8; };
  for (int sheet = 0; sheet < 2; ++sheet)
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < n; ++j) sc.pts.push_back({double(i) + sheet * 0.5, double(j), sheet * 0.75 + lat(0.5)});
  for (int sheet = 0; sheet < 2; ++sheet)
    for (int i = 0; i + 1 < n; ++i)
      for (int j = 0; j + 1 < n; ++j) {
        const std::int32_t a = sheet * n * n + i * n + j, b = a + n, c = a + n + 1, d = a + 1;
        sc.tris.push_back({a, b, c});
        sc.tris.push_back({a, c, d});
      }
  const std::int32_t base = std::int32_t(sc.pts.size());
  sc.pts.push_back({-0.3, -0.2, 0.4});
  sc.pts.push_back({double(n) + 0.1, 0.3, 0.5});
  sc.pts.push_back({0.2, double(n) + 0.2, 0.45});
  sc.pts.push_back({double(n) * 0.5, double(n) * 0.5, 3.0});
  sc.tris.push_back({base, base + 1, base + 2});
  sc.tris.push_back({base, base + 1, base + 3});
  sc.tris.push_back({base + 1, base + 2, base + 3});
  return sc;
}

}  // namespace

/// The index on `threads` threads against the whole search, over random moves.
void check_index_over_random_moves(int threads, std::size_t min_tris);

TEST(SoupDefectIndex, FindsTheSamePairsAsTheWholeSearchOverRandomMoves) { check_index_over_random_moves(1, 0); }

TEST(SoupDefectIndex, SameResultOnAnyThreadCount) {
  // The pair loops, exact tests and updates in chunks on the pool: the same pairs, call by
  // call (large scenes: the rebuilds' buckets and the half-of-all moves make many chunks);
  // find_soup_defects_of's pair loops on the same threads too (the remeshing guard's).
  check_index_over_random_moves(2, 3000);
}

void check_index_over_random_moves(int threads, std::size_t min_tris) {
  // The fairing guard's use: a sequence of calls, each after a few (or, now and then, half
  // of all) vertices moved, with the moved vertices' triangles as candidates. Every call must
  // give exactly the pairs of the whole search (find_soup_defects: box_self_intersection_d
  // over all triangles; no two vertices ever coincide, so its welding changes nothing) that
  // hold a candidate, and the candidates' degeneracies — through the incremental updates
  // (a triangle moved once, several times, made degenerate and back) and the rebuilds.
  xsect::test::Lcg rng{31337};
  auto pick = [&](std::size_t n) { return std::min(n - 1, std::size_t((rng() + 1) / 2 * double(n))); };
  std::size_t found = 0, degenerate = 0, calls = 0, rebuilds = 0;
  for (int trial = 0; trial < 6; ++trial) {
    LatticeScene sc = stacked_sheets(rng, 9 + 2 * trial);
    for (int n = 9 + 2 * trial; sc.tris.size() < min_tris;) sc = stacked_sheets(rng, n += 8);
    const std::vector<std::optional<xsect::Vector3>> filters{std::nullopt, xsect::Vector3{0.1, -0.2, 1}};
    const std::optional<xsect::Vector3> filter = filters[std::size_t(trial) % 2];
    xsect::meshing::SoupDefectIndex index(sc.tris, filter, threads);
    std::vector<std::vector<std::int32_t>> tris_of(sc.pts.size());
    for (std::size_t t = 0; t < sc.tris.size(); ++t)
      for (std::int32_t x : sc.tris[t]) tris_of[std::size_t(x)].push_back(std::int32_t(t));
    for (int round = 0; round < 60; ++round) {
      std::vector<Point3> v = sc.pts;
      std::set<std::int32_t> moved;
      const std::size_t count = round == 0 ? 0 : round % 15 == 0 ? v.size() / 2 : 1 + pick(6);
      for (std::size_t k = 0; k < count; ++k) {
        const std::int32_t x = std::int32_t(pick(v.size()));
        if (rng() < -0.8 && !tris_of[std::size_t(x)].empty()) {  // onto a neighbour's edge: degenerate
          const Tri& q = sc.tris[std::size_t(tris_of[std::size_t(x)][0])];
          const std::int32_t a = q[0] == x ? q[1] : q[0], b = q[2] == x ? q[1] : q[2];
          v[std::size_t(x)] = 0.5 * (v[std::size_t(a)] + v[std::size_t(b)]);
        } else {
          v[std::size_t(x)] = v[std::size_t(x)] + Point3{(rng() * 6) / 8, (rng() * 6) / 8, std::floor(rng() * 4) / 8};
        }
        moved.insert(x);
      }
      const std::vector<std::size_t> ids = xsect::meshing::equal_coordinate_ids(v);
      if (*std::max_element(ids.begin(), ids.end()) + 1 != v.size())
        continue;  // two vertices coincide: the whole search would weld them (skip the move)
      sc.pts = v;
      std::vector<std::int32_t> cand;
      for (std::int32_t x : moved) cand.insert(cand.end(), tris_of[std::size_t(x)].begin(), tris_of[std::size_t(x)].end());
      if (round == 0)
        for (std::size_t t = 0; t < sc.tris.size(); ++t) cand.push_back(std::int32_t(t));
      std::sort(cand.begin(), cand.end());
      cand.erase(std::unique(cand.begin(), cand.end()), cand.end());
      const auto full = xsect::meshing::find_soup_defects(v, sc.tris);
      std::vector<std::pair<std::int32_t, std::int32_t>> expect;
      for (std::int32_t c : cand)
        if (full.degenerate[std::size_t(c)]) expect.emplace_back(c, c);
      for (const auto& [i, j] : full.intersecting)
        if (std::binary_search(cand.begin(), cand.end(), std::int32_t(i)) ||
            std::binary_search(cand.begin(), cand.end(), std::int32_t(j)))
          expect.emplace_back(std::int32_t(i), std::int32_t(j));
      std::sort(expect.begin(), expect.end());
      ASSERT_EQ(index.defects_of(v, cand), expect) << "trial " << trial << " round " << round;
      ASSERT_EQ(xsect::meshing::find_soup_defects_of(v, sc.tris, cand, xsect::meshing::VertexIdentity::index, filter,
                                                     threads),
                expect)
          << "trial " << trial << " round " << round;
      ++calls;
      for (const auto& [i, j] : expect) (i == j ? degenerate : found) += 1;
    }
    rebuilds += index.rebuilds();
  }
  EXPECT_GT(found, 200u);          // the moves make intersections
  EXPECT_GT(degenerate, 5u);       // and degenerate triangles
  EXPECT_LT(rebuilds, calls / 4);  // most calls were incremental
  EXPECT_GT(rebuilds, 6u);         // and the half-of-all moves rebuilt it
}
