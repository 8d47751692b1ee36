// Sphere phantoms: every plane family gives the expected sections, exact shared-edge
// partitions whose vertices lie on the sphere circles (or the fan boundary) and whose labels
// agree with the analytic truth; truth JSON round trip; the CLI writes both files.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>
#include <set>

#include "common/run_cli.h"
#include "xsect/common/errors.h"
#include "xsect/eval/sphere_phantom.h"
#include "xsect/sections/io.h"
#include "xsect/sections/validate.h"

using namespace xsect;
using namespace xsect::eval;
using sections::Label;
using sections::Section;
using sections::SectionSet;

namespace {

constexpr double kPi = 3.14159265358979323846;

struct Circle2 {
  Point2 c;
  double r;
};

// Circles of the phantom in the section's plane (the analytic cut, not the polygons).
std::vector<Circle2> true_circles(const SpherePhantom& ph, const Section& s) {
  std::vector<Circle2> out;
  const Point3 n = s.normal();
  for (const auto& sp : ph.spheres) {
    const double h = dot(sp.center - s.origin, n);
    if (std::abs(h) >= sp.radius) continue;
    out.push_back({s.to_plane(sp.center), std::sqrt(sp.radius * sp.radius - h * h)});
  }
  return out;
}

double dist(const Point2& a, const Point2& b) { return std::hypot(a.x - b.x, a.y - b.y); }

double dist_to_segment(const Point2& p, const Point2& a, const Point2& b) {
  const double dx = b.x - a.x, dy = b.y - a.y;
  const double l2 = dx * dx + dy * dy;
  double t = l2 > 0 ? ((p.x - a.x) * dx + (p.y - a.y) * dy) / l2 : 0;
  t = std::clamp(t, 0.0, 1.0);
  return dist(p, {a.x + t * dx, a.y + t * dy});
}

double dist_to_ring(const Point2& p, const Ring2& r) {
  double d = HUGE_VAL;
  for (std::size_t i = 0; i < r.size(); ++i)
    d = std::min(d, dist_to_segment(p, r[i], r[(i + 1) % r.size()]));
  return d;
}

bool in_ring(const Point2& p, const Ring2& r) {  // even-odd, double (test use only)
  bool in = false;
  for (std::size_t i = 0, j = r.size() - 1; i < r.size(); j = i++)
    if ((r[i].y > p.y) != (r[j].y > p.y) &&
        p.x < (r[j].x - r[i].x) * (p.y - r[i].y) / (r[j].y - r[i].y) + r[i].x)
      in = !in;
  return in;
}

bool in_polygon(const Point2& p, const Polygon2WithHoles& poly) {
  if (!in_ring(p, poly.outer)) return false;
  for (const auto& h : poly.holes)
    if (in_ring(p, h)) return false;
  return true;
}

double dist_to_boundary(const Point2& p, const Polygon2WithHoles& poly) {
  double d = dist_to_ring(p, poly.outer);
  for (const auto& h : poly.holes) d = std::min(d, dist_to_ring(p, h));
  return d;
}

// A point well inside the region: the best of a grid over its bounding box.
std::pair<Point2, double> deep_point(const Polygon2WithHoles& poly) {
  double x0 = HUGE_VAL, y0 = HUGE_VAL, x1 = -HUGE_VAL, y1 = -HUGE_VAL;
  for (const auto& p : poly.outer) {
    x0 = std::min(x0, p.x), x1 = std::max(x1, p.x), y0 = std::min(y0, p.y), y1 = std::max(y1, p.y);
  }
  Point2 best{};
  double best_d = -1;
  const int n = 40;
  for (int i = 0; i <= n; ++i)
    for (int j = 0; j <= n; ++j) {
      const Point2 p{x0 + (x1 - x0) * (i + 0.37) / (n + 1), y0 + (y1 - y0) * (j + 0.61) / (n + 1)};
      if (!in_polygon(p, poly)) continue;
      const double d = dist_to_boundary(p, poly);
      if (d > best_d) best_d = d, best = p;
    }
  return {best, best_d};
}

std::set<Label> labels_of(const SectionSet& s) {
  std::set<Label> out;
  for (const auto& sec : s.sections)
    for (const auto& r : sec.regions) out.insert(r.label);
  return out;
}

double fan_extent_radius(const SpherePhantom& ph) {
  Point3 c;
  for (const auto& s : ph.spheres) c = c + s.center;
  c = (1.0 / ph.spheres.size()) * c;
  double r = 0;
  for (const auto& s : ph.spheres) r = std::max(r, norm(s.center - c) + s.radius);
  return r;
}

class SpherePhantomFamily : public ::testing::TestWithParam<PlaneFamily> {
 protected:
  void SetUp() override {
    opt.planes = GetParam();
    set = make_sphere_phantom_sections(ph, opt, &stats);
  }
  SpherePhantom ph = default_sphere_phantom();
  SpherePhantomOptions opt;
  SpherePhantomStats stats;
  SectionSet set;
};

TEST_P(SpherePhantomFamily, ProducesTheDefaultNumberOfSectionsWithOrthonormalAxes) {
  ASSERT_EQ(static_cast<int>(set.sections.size()), default_plane_count(GetParam()));
  EXPECT_EQ(stats.count, default_plane_count(GetParam()));
  EXPECT_EQ(stats.segments, default_segments(GetParam()));
  EXPECT_EQ(stats.vertices, sections::count_vertices(set));
  EXPECT_FALSE(set.box.has_value());
  EXPECT_EQ(set.labels.size(), 15u);
  for (std::size_t i = 0; i < set.sections.size(); ++i) {
    const Section& s = set.sections[i];
    EXPECT_EQ(s.id, (i < 10 ? "s0" : "s") + std::to_string(i));
    EXPECT_NEAR(norm(s.u), 1, 1e-12);
    EXPECT_NEAR(norm(s.v), 1, 1e-12);
    EXPECT_NEAR(dot(s.u, s.v), 0, 1e-12);
    EXPECT_EQ(s.known.has_value(), GetParam() == PlaneFamily::fan) << s.id;
    if (GetParam() != PlaneFamily::fan) {
      EXPECT_FALSE(s.regions.empty()) << s.id;
    }
    for (const auto& r : s.regions) {
      EXPECT_GE(r.label, 1);
      EXPECT_LE(r.label, 15);
      EXPECT_GT(signed_area(r.shape.outer), 0) << s.id << ": outer ring not CCW";
      for (const auto& h : r.shape.holes) EXPECT_LT(signed_area(h), 0) << s.id << ": hole not CW";
    }
  }
}

TEST_P(SpherePhantomFamily, PassesSectionValidationWithoutRepairs) {
  SectionSet copy = set;
  sections::ReadNotes notes;
  ASSERT_NO_THROW(sections::validate_sections(copy, "phantom", &notes));
  EXPECT_TRUE(notes.messages.empty()) << notes.messages.front();
  EXPECT_EQ(sections::sections_to_json(copy), sections::sections_to_json(set))
      << "validation changed the phantom";
}

TEST_P(SpherePhantomFamily, NeighbouringRegionsShareIdenticalEdgesAndNeverOverlap) {
  std::size_t shared = 0;
  for (const Section& s : set.sections) {
    // Each directed edge at most once (no overlap along an edge); shared edges appear once
    // in each direction with bit-identical endpoints.
    std::map<std::pair<std::pair<double, double>, std::pair<double, double>>, int> directed;
    auto add_ring = [&](const Ring2& r) {
      for (std::size_t i = 0; i < r.size(); ++i) {
        const Point2 a = r[i], b = r[(i + 1) % r.size()];
        ASSERT_NE(a, b) << s.id << ": zero-length edge";
        ++directed[{{a.x, a.y}, {b.x, b.y}}];
      }
    };
    for (const auto& r : s.regions) {
      add_ring(r.shape.outer);
      for (const auto& h : r.shape.holes) add_ring(h);
    }
    for (const auto& [e, n] : directed) {
      EXPECT_EQ(n, 1) << s.id << ": directed edge used twice (overlapping regions)";
      if (directed.count({e.second, e.first})) ++shared;
    }
  }
  EXPECT_GT(shared, 0u) << "no region shares an edge with another";
}

TEST_P(SpherePhantomFamily, EveryVertexLiesOnASphereCircleOrOnTheFanBoundary) {
  const int m = stats.segments;
  const double R = fan_extent_radius(ph);
  std::size_t on_circle = 0, total = 0;
  for (const Section& s : set.sections) {
    const auto circles = true_circles(ph, s);
    auto check = [&](const Point2& p) {
      ++total;
      bool ok = false;
      for (const auto& c : circles) {
        const double d = dist(p, c.c), sagitta = c.r * (1 - std::cos(kPi / m));
        if (std::abs(d - c.r) <= 1e-9 * (1 + c.r)) ++on_circle, ok = true;
        // Crossings of two polygon edges lie on a chord: inside the circle by <= sagitta.
        if (d <= c.r + 1e-9 && d >= c.r - sagitta - 1e-9) ok = true;
        if (ok) break;
      }
      if (!ok && s.known) ok = dist_to_ring(p, s.known->front().outer) <= 1e-9;
      EXPECT_TRUE(ok) << s.id << ": vertex (" << p.x << ", " << p.y << ") on no circle";
    };
    for (const auto& r : s.regions) {
      for (const auto& p : r.shape.outer) check(p);
      for (const auto& h : r.shape.holes)
        for (const auto& p : h) check(p);
    }
    if (!s.known) continue;
    // The known region is the fan: apex at the origin, beam along +v, annular sector.
    const double half = 0.5 * opt.fan_opening_deg * kPi / 180;
    const double r0 = opt.fan_min_depth * R, r1 = opt.fan_max_depth * R;
    const double sag = 1 - std::cos(half / std::ceil(m * opt.fan_opening_deg / 360.0));
    ASSERT_EQ(s.known->size(), 1u);
    for (const auto& p : s.known->front().outer) {
      const double rho = std::hypot(p.x, p.y), ang = std::atan2(p.x, p.y);
      const bool on_arc = (rho <= r0 + 1e-9 && rho >= r0 * (1 - sag) - 1e-9) ||
                          (rho <= r1 + 1e-9 && rho >= r1 * (1 - sag) - 1e-9);
      const bool on_side = std::abs(std::abs(ang) - half) <= 1e-9;
      EXPECT_TRUE(on_arc || on_side) << s.id << ": known vertex off the fan";
    }
  }
  EXPECT_GT(on_circle, total / 4) << "few vertices are polygon vertices on the circles";
}

TEST_P(SpherePhantomFamily, LabelOfARegionInteriorPointMatchesTheTruth) {
  // A point farther from the region boundary than the polygonisation error (the sagitta)
  // must carry the same label as the exact spheres.
  double r_max = 0;
  for (const auto& sp : ph.spheres) r_max = std::max(r_max, sp.radius);
  const double worst_sagitta = r_max * (1 - std::cos(kPi / stats.segments));
  std::size_t checked = 0, regions = 0;
  for (const Section& s : set.sections)
    for (const auto& r : s.regions) {
      ++regions;
      const auto [p, depth] = deep_point(r.shape);
      if (depth <= worst_sagitta + 1e-6) continue;  // a sliver thinner than the error
      ++checked;
      EXPECT_EQ(label_at(ph, s.to_world(p)), r.label)
          << s.id << ": region " << sphere_label_name(r.label) << " at (" << p.x << ", " << p.y
          << ")";
      if (s.known) {
        EXPECT_TRUE(in_polygon(p, s.known->front())) << s.id;
      }
    }
  EXPECT_GE(checked * 10, regions * 8) << checked << " of " << regions << " regions checked";
}

TEST_P(SpherePhantomFamily, ShowsAllFifteenLabelsWithDefaults) {
  std::set<Label> all;
  for (Label l = 1; l <= 15; ++l) all.insert(l);
  EXPECT_EQ(labels_of(set), all);
}

TEST_P(SpherePhantomFamily, WritesAndReadsBackBitExact) {
  const auto dir = test::fresh_dir("phantom_roundtrip_" + to_string(GetParam()));
  const std::string path = (dir / "sections.json").string();
  sections::write_sections_json(set, path);
  const SectionSet back = sections::read_sections_json(path);
  EXPECT_EQ(sections::sections_to_json(back), sections::sections_to_json(set));
  std::filesystem::remove_all(dir);
}

INSTANTIATE_TEST_SUITE_P(All, SpherePhantomFamily,
                         ::testing::Values(PlaneFamily::parallel, PlaneFamily::orthogonal,
                                           PlaneFamily::oblique, PlaneFamily::fan),
                         [](const auto& info) { return to_string(info.param); });

TEST(SpherePhantom, DefaultPhantomHasAllFifteenLabelsInSpace) {
  const SpherePhantom ph = default_sphere_phantom();
  ASSERT_EQ(ph.spheres.size(), 4u);
  const Box3 b = truth_box(ph);
  std::map<Label, int> count;
  const int n = 48;
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j)
      for (int k = 0; k < n; ++k)
        ++count[label_at(ph, {b.min.x + (b.max.x - b.min.x) * (i + 0.5) / n,
                              b.min.y + (b.max.y - b.min.y) * (j + 0.5) / n,
                              b.min.z + (b.max.z - b.min.z) * (k + 0.5) / n})];
  for (Label l = 0; l <= 15; ++l) EXPECT_GT(count[l], 50) << "label " << l;
  EXPECT_EQ(count.size(), 16u);
}

TEST(SpherePhantom, LabelAtIsTheBitmaskOfContainingSpheres) {
  SpherePhantom ph;
  ph.spheres = {{{0, 0, 0}, 2}, {{3, 0, 0}, 2}};
  EXPECT_EQ(label_at(ph, {-1, 0, 0}), 1);
  EXPECT_EQ(label_at(ph, {1.5, 0, 0}), 3);
  EXPECT_EQ(label_at(ph, {4, 0, 0}), 2);
  EXPECT_EQ(label_at(ph, {10, 0, 0}), 0);
  EXPECT_EQ(label_at(ph, {2, 0, 0}), 2);  // on sphere 0: outside it (open balls)
  EXPECT_EQ(sphere_label_name(1), "A");
  EXPECT_EQ(sphere_label_name(11), "ABD");
  EXPECT_EQ(sphere_label_name(15), "ABCD");
}

TEST(SpherePhantom, LabelTableHasDistinctNamesAndColours) {
  const auto t = sphere_label_table(4);
  ASSERT_EQ(t.size(), 15u);
  std::set<std::string> names;
  std::set<std::array<double, 3>> colours;
  for (std::size_t i = 0; i < t.size(); ++i) {
    EXPECT_EQ(t[i].id, static_cast<Label>(i + 1));
    names.insert(t[i].name);
    colours.insert(t[i].color);
    for (double c : t[i].color) EXPECT_TRUE(c >= 0 && c <= 1);
  }
  EXPECT_EQ(names.size(), 15u);
  EXPECT_EQ(colours.size(), 15u);
}

TEST(SpherePhantom, NestedSpheresGiveARegionWithAHoleAndDisjointOnesTwoRegions) {
  SpherePhantom ph;
  ph.spheres = {{{0, 0, 0}, 10}, {{1, 0, 0}, 3}, {{30, 0, 0}, 4}};
  SpherePhantomOptions o;
  o.count = 1;  // the plane z = 0 (the middle of the z extent)
  o.segments = 16;
  const SectionSet s = make_sphere_phantom_sections(ph, o);
  ASSERT_EQ(s.sections.size(), 1u);
  std::map<Label, const sections::Region*> by_label;
  for (const auto& r : s.sections[0].regions) by_label[r.label] = &r;
  ASSERT_EQ(by_label.size(), 3u);
  ASSERT_TRUE(by_label.count(1) && by_label.count(3) && by_label.count(4));
  ASSERT_EQ(by_label[1]->shape.holes.size(), 1u);  // A around AB
  EXPECT_EQ(by_label[1]->shape.holes[0].size(), 16u);
  EXPECT_TRUE(by_label[3]->shape.holes.empty());
  EXPECT_EQ(by_label[4]->shape.outer.size(), 16u);
  SectionSet copy = s;
  EXPECT_NO_THROW(sections::validate_sections(copy, "nested"));
}

TEST(SpherePhantom, FanRegionsLieInsideTheirKnownRegion) {
  SpherePhantomOptions o;
  o.planes = PlaneFamily::fan;
  const SectionSet s = make_sphere_phantom_sections(default_sphere_phantom(), o);
  std::size_t partial = 0;
  for (const auto& sec : s.sections) {
    ASSERT_TRUE(sec.known.has_value());
    const auto& known = sec.known->front();
    double area = 0;
    std::set<std::pair<double, double>> known_vertices;
    for (const auto& p : known.outer) known_vertices.insert({p.x, p.y});
    for (const auto& r : sec.regions) {
      area += signed_area(r.shape.outer);
      for (const auto& h : r.shape.holes) area += signed_area(h);
      for (const auto& p : r.shape.outer) {
        // Inside, or exactly a vertex of the known ring (shared rounded vertex).
        const bool inside = in_polygon(p, known) && dist_to_ring(p, known.outer) > 0;
        const bool shared = known_vertices.count({p.x, p.y}) > 0;
        EXPECT_TRUE(inside || shared) << sec.id << ": region vertex outside the fan";
      }
    }
    EXPECT_LE(area, signed_area(known.outer) * (1 + 1e-12)) << sec.id;
    // Partial: some sphere disk reaches beyond the fan.
    bool beyond = false;
    for (const auto& c : true_circles(default_sphere_phantom(), sec))
      for (int k = 0; k < 32 && !beyond; ++k) {
        const Point2 p{c.c.x + 0.9 * c.r * std::cos(k * kPi / 16),
                       c.c.y + 0.9 * c.r * std::sin(k * kPi / 16)};
        beyond = !in_polygon(p, known);
      }
    partial += beyond;
  }
  EXPECT_EQ(partial, s.sections.size()) << "every fan frame should cut the object partially";
}

TEST(SpherePhantom, SeedsReproduceAndDifferentSeedsDiffer) {
  for (auto fam : {PlaneFamily::oblique, PlaneFamily::fan}) {
    SpherePhantomOptions o;
    o.planes = fam;
    o.seed = 7;
    const auto a = sections::sections_to_json(make_sphere_phantom_sections(default_sphere_phantom(), o));
    const auto b = sections::sections_to_json(make_sphere_phantom_sections(default_sphere_phantom(), o));
    o.seed = 8;
    const auto c = sections::sections_to_json(make_sphere_phantom_sections(default_sphere_phantom(), o));
    EXPECT_EQ(a, b) << to_string(fam);
    EXPECT_NE(a, c) << to_string(fam);
  }
}

TEST(SpherePhantom, CountAndSegmentsOptionsAreHonouredAndBadOnesRejected) {
  SpherePhantomOptions o;
  o.count = 5;
  o.segments = 8;
  SpherePhantomStats st;
  const SectionSet s = make_sphere_phantom_sections(default_sphere_phantom(), o, &st);
  EXPECT_EQ(s.sections.size(), 5u);
  EXPECT_EQ(st.segments, 8);
  o.count = 0;
  EXPECT_THROW(make_sphere_phantom_sections(default_sphere_phantom(), o), InputError);
  o.count = 5;
  o.segments = 7;
  EXPECT_THROW(make_sphere_phantom_sections(default_sphere_phantom(), o), InputError);
  o = {};
  o.planes = PlaneFamily::orthogonal;
  o.count = 4;
  EXPECT_THROW(make_sphere_phantom_sections(default_sphere_phantom(), o), InputError);
  EXPECT_EQ(parse_plane_family("fan"), PlaneFamily::fan);
  EXPECT_FALSE(parse_plane_family("spiral").has_value());
}

TEST(TruthJson, RoundTripsAndNamesTheBadField) {
  const SpherePhantom ph = default_sphere_phantom();
  const SpherePhantom back = parse_truth_json(truth_to_json(ph), "truth.json");
  ASSERT_EQ(back.spheres.size(), ph.spheres.size());
  for (std::size_t i = 0; i < ph.spheres.size(); ++i) {
    EXPECT_EQ(back.spheres[i].center, ph.spheres[i].center);
    EXPECT_EQ(back.spheres[i].radius, ph.spheres[i].radius);
  }
  const std::string bad =
      R"({"format":"xsect-truth","version":1,"kind":"spheres","labels":"bitmask",)"
      R"("spheres":[{"center":[0,0,0],"radius":1},{"center":[1,0,0],"radius":-2}]})";
  try {
    parse_truth_json(bad, "t.json");
    FAIL() << "negative radius accepted";
  } catch (const InputError& e) {
    EXPECT_EQ(e.file, "t.json");
    EXPECT_EQ(e.field, "spheres[1].radius");
  }
  EXPECT_THROW(parse_truth_json(R"({"format":"other","version":1})", "t.json"), InputError);
  EXPECT_THROW(parse_truth_json("{not json", "t.json"), InputError);
}

TEST(PhantomCli, WritesSectionsAndTruthAndReportsWhere) {
  const auto dir = test::fresh_dir("phantom_cli");
  const auto r = test::run_cli("phantom spheres -o '" + dir.string() + "' --planes fan --count 4");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find((dir / "sections.json").string()), std::string::npos) << r.out;
  EXPECT_NE(r.out.find((dir / "truth.json").string()), std::string::npos) << r.out;
  const SectionSet s = sections::read_sections_json((dir / "sections.json").string());
  EXPECT_EQ(s.sections.size(), 4u);
  const SpherePhantom t = read_truth_json((dir / "truth.json").string());
  EXPECT_EQ(t.spheres.size(), 4u);
  std::filesystem::remove_all(dir);
}

TEST(PhantomCli, BadOptionsAreUsageErrorsAndAnUnwritableFolderIsAnInputError) {
  const auto dir = test::fresh_dir("phantom_cli_bad");
  const std::string o = " -o '" + dir.string() + "/x'";
  EXPECT_EQ(test::run_cli("phantom spheres" + o).exit_code, 0);
  EXPECT_EQ(test::run_cli("phantom spheres --count 0" + o).exit_code, 2);
  EXPECT_EQ(test::run_cli("phantom spheres --planes spiral" + o).exit_code, 2);
  EXPECT_EQ(test::run_cli("phantom spheres --segments 7" + o).exit_code, 2);
  EXPECT_EQ(test::run_cli("phantom spheres --planes orthogonal --count 5" + o).exit_code, 2);
  EXPECT_EQ(test::run_cli("phantom spheres").exit_code, 2);  // -o is required
  const auto help = test::run_cli("phantom spheres --help");
  EXPECT_EQ(help.exit_code, 0);
  EXPECT_NE(help.out.find("oblique"), std::string::npos) << help.out;
  // A folder below a regular file cannot be created.
  { std::ofstream(dir / "file") << "x"; }
  const auto bad = test::run_cli("phantom spheres -o '" + (dir / "file" / "sub").string() + "'");
  EXPECT_EQ(bad.exit_code, 1) << bad.err;
  EXPECT_NE(bad.err.find("cannot create"), std::string::npos) << bad.err;
  std::filesystem::remove_all(dir);
}

}  // namespace
