// validate_sections: one test per refused defect (testdata/bad/<defect>.json), repairs are
// reported, and a good file passes unchanged.
#include <gtest/gtest.h>

#include <cmath>

#include "xsect/common/errors.h"
#include "xsect/sections/io.h"
#include "xsect/sections/validate.h"

using namespace xsect;
using namespace xsect::sections;

namespace {

struct Defect {
  const char* file;     // testdata/bad/<file>.json
  const char* section;  // expected section id ("" = none)
  const char* field;    // expected field (prefix)
  const char* problem;  // expected words of the problem
};

std::ostream& operator<<(std::ostream& o, const Defect& d) { return o << d.file; }

const Defect kDefects[] = {
    {"self_intersecting_region", "s1", "regions[0].outer", "self-intersecting"},
    {"ring_with_two_vertices", "s0", "regions[0].outer", "2 distinct vertices"},
    {"collinear_ring", "s0", "regions[0].outer", "zero area"},
    {"ring_touching_itself", "s0", "regions[0].outer", "self-intersecting"},
    {"hole_outside_outer", "s0", "regions[0].holes[0]", "not inside the outer ring"},
    {"hole_crossing_outer", "s0", "regions[0].holes[0]", "not inside the outer ring"},
    {"overlapping_holes", "s0", "regions[0].holes[0]", "overlaps holes[1]"},
    {"overlapping_regions", "s0", "regions[0]", "overlaps regions[2]"},
    {"region_inside_another_region", "s0", "regions[0]", "overlaps regions[1]"},
    {"region_outside_known", "s0", "regions[1]", "leaves the known region"},
    {"overlapping_known", "s0", "known[0]", "overlaps known[1]"},
    {"unknown_label", "s0", "regions[1].label", "not in the label table"},
    {"negative_label", "s0", "regions[0].label", "negative label"},
    {"duplicate_label_id", "", "labels[1].id", "duplicate label id"},
    {"negative_label_id", "", "labels[1].id", "negative label id"},
    {"color_out_of_range", "", "labels[0].color", "outside [0, 1]"},
    {"box_min_not_below_max", "", "box", "min must be below max"},
    {"vertex_outside_box", "s0", "regions[0].outer", "outside the box"},
    {"no_sections", "", "sections", "no sections"},
    {"axes_not_orthogonal", "tilted", "v", "not orthogonal"},
    {"axis_not_unit", "short", "u", "not unit length"},
    {"duplicate_section_id", "a", "id", "duplicate section id"},
    {"empty_known_region", "s0", "known", "empty known region"},
};

class RefusesDefect : public ::testing::TestWithParam<Defect> {};

}  // namespace

TEST_P(RefusesDefect, AndNamesTheSectionAndField) {
  const Defect& d = GetParam();
  const std::string path = std::string(XSECT_TESTDATA) + "/bad/" + d.file + ".json";
  SectionSet s = read_sections_json(path);  // the file itself is well-formed JSON
  try {
    validate_sections(s, path);
    FAIL() << d.file << ": accepted";
  } catch (const InputError& e) {
    const std::string m = e.what();
    EXPECT_EQ(e.file, path);
    if (*d.section) {
      ASSERT_TRUE(e.section_id.has_value()) << m;
      EXPECT_EQ(*e.section_id, d.section) << m;
    } else {
      EXPECT_FALSE(e.section_id.has_value()) << m;
    }
    EXPECT_EQ(e.field.rfind(d.field, 0), 0u) << "field '" << e.field << "' in: " << m;
    EXPECT_NE(e.problem.find(d.problem), std::string::npos) << m;
    EXPECT_EQ(m.find('\n'), std::string::npos) << "one line: " << m;
  }
}

INSTANTIATE_TEST_SUITE_P(BadFiles, RefusesDefect, ::testing::ValuesIn(kDefects),
                         [](const auto& info) { return std::string(info.param.file); });

TEST(ValidateSections, RepairsDuplicatesOrientationAndAxesAndReportsThem) {
  const std::string path = std::string(XSECT_TESTDATA) + "/sections/repairable.json";
  SectionSet s = read_sections_json(path);
  ReadNotes notes;
  validate_sections(s, path, &notes);
  const Section& sec = s.sections[0];
  // Duplicate and closing vertices gone, outer counter-clockwise, hole clockwise.
  ASSERT_EQ(sec.regions[0].shape.outer.size(), 4u);
  EXPECT_GT(signed_area(sec.regions[0].shape.outer), 0);
  ASSERT_EQ(sec.regions[0].shape.holes.size(), 1u);
  EXPECT_LT(signed_area(sec.regions[0].shape.holes[0]), 0);
  // Axes re-orthonormalised.
  EXPECT_NEAR(norm(sec.u), 1.0, 1e-15);
  EXPECT_NEAR(norm(sec.v), 1.0, 1e-15);
  EXPECT_NEAR(dot(sec.u, sec.v), 0.0, 1e-15);
  std::string all;
  for (const auto& m : notes.messages) all += m + "\n";
  EXPECT_NE(all.find("re-orthonormalised"), std::string::npos) << all;
  EXPECT_NE(all.find("1 duplicate vertices removed"), std::string::npos) << all;
  EXPECT_NE(all.find("1 repeated closing vertices removed"), std::string::npos) << all;
  EXPECT_NE(all.find("2 rings reversed"), std::string::npos) << all;
  EXPECT_NE(all.find("without regions"), std::string::npos) << all;
  // Validating the repaired set again changes nothing and reports nothing but the empty section.
  const SectionSet once = s;
  ReadNotes again;
  validate_sections(s, path, &again);
  EXPECT_EQ(again.messages.size(), 1u);
  EXPECT_EQ(sections_to_json(s), sections_to_json(once));
}

TEST(ValidateSections, AcceptsRegionsSharingEdgesAndHolesTouchingAtAVertex) {
  SectionSet s;
  s.labels = {{1, "a", {1, 0, 0}}, {2, "b", {0, 1, 0}}};
  Section sec;
  sec.id = "s";
  // Two squares sharing an edge; the first has two holes touching each other at (2, 2).
  sec.regions.push_back({1, {{{0, 0}, {4, 0}, {4, 4}, {0, 4}},
                             {{{1, 1}, {1, 2}, {2, 2}, {2, 1}}, {{2, 2}, {2, 3}, {3, 3}, {3, 2}}}}});
  sec.regions.push_back({2, {{{4, 0}, {8, 0}, {8, 4}, {4, 4}}, {}}});
  // A third region filling the first hole exactly (shares all its edges).
  sec.regions.push_back({2, {{{1, 1}, {2, 1}, {2, 2}, {1, 2}}, {}}});
  sec.known = std::vector<Polygon2WithHoles>{{{{-1, -1}, {9, -1}, {9, 5}, {-1, 5}}, {}}};
  s.sections.push_back(sec);
  s.box = Box3{{-1, -1, -1}, {9, 5, 1}};
  ReadNotes notes;
  EXPECT_NO_THROW(validate_sections(s, "mem", &notes));
  EXPECT_TRUE(notes.messages.empty());
  // ...and the same set with the third region shifted into the second is refused.
  s.sections[0].regions[2].shape.outer = {{4.5, 1}, {5.5, 1}, {5.5, 2}, {4.5, 2}};
  EXPECT_THROW(validate_sections(s, "mem"), InputError);
}

TEST(ValidateSections, ReaderErrorsNameTheJsonPath) {
  const std::string dir = std::string(XSECT_TESTDATA) + "/bad/";
  const std::pair<const char*, const char*> cases[] = {
      {"number_overflow.json", "sections[0].origin[0]"},
      {"wrong_version.json", "version"},
      {"missing_regions.json", "sections[0].regions"}};
  for (const auto& [file, field] : cases) {
    try {
      read_sections_json(dir + file);
      ADD_FAILURE() << file << ": accepted";
    } catch (const InputError& e) {
      EXPECT_EQ(e.field, field) << e.what();
    }
  }
}

TEST(ValidateSections, SplitsPinchedRingsIntoTouchingRingsAndReportsIt) {
  SectionSet s;
  s.labels = {{1, "a", {1, 0, 0}}};
  Section sec;
  sec.id = "pinch";
  // Figure eight through (2, 0): two lobes -> two regions touching at a vertex.
  sec.regions.push_back({1, {{{0, 0}, {2, 0}, {4, -2}, {6, 0}, {4, 2}, {2, 0}, {0, 2}}, {}}});
  // Keyhole: a square whose ring runs in along the spike (12, 4)-(12, 2) and round a
  // clockwise loop -> the spike is dropped, the loop becomes a hole.
  sec.regions.push_back({1, {{{10, 0}, {14, 0}, {14, 4}, {12, 4}, {12, 2}, {11, 3}, {13, 3}, {12, 2},
                              {12, 4}, {10, 4}},
                             {}}});
  s.sections.push_back(sec);
  ReadNotes notes;
  validate_sections(s, "mem", &notes);
  const auto& r = s.sections[0].regions;
  ASSERT_EQ(r.size(), 3u);
  EXPECT_TRUE(r[0].shape.holes.empty());
  EXPECT_TRUE(r[1].shape.holes.empty());
  ASSERT_EQ(r[2].shape.holes.size(), 1u);
  EXPECT_DOUBLE_EQ(signed_area(r[0].shape.outer) + signed_area(r[1].shape.outer), 8.0 + 2.0);
  EXPECT_DOUBLE_EQ(signed_area(r[2].shape.outer) + signed_area(r[2].shape.holes[0]), 16.0 - 1.0);
  ASSERT_EQ(notes.messages.size(), 1u);
  EXPECT_NE(notes.messages[0].find("pinched rings split"), std::string::npos) << notes.messages[0];
}

namespace {
/// Two partial sections on the plane z = 1: a with the standard frame, known [0, 4]^2; b
/// with the reflected frame (u, v) = (y, x) from origin (2, 0, 1), known s in [0, 4] (world
/// y), t in [t0, t1] (world x = 2 + t).
SectionSet one_plane(double t0, double t1) {
  SectionSet s;
  s.labels = {{1, "a", {1, 0, 0}}};
  Section a;
  a.id = "a";
  a.origin = {0, 0, 1};
  a.known = std::vector<Polygon2WithHoles>{{{{0, 0}, {4, 0}, {4, 4}, {0, 4}}, {}}};
  a.regions.push_back({1, {{{1, 1}, {2, 1}, {2, 2}}, {}}});
  Section b;
  b.id = "b";
  b.origin = {2, 0, 1};
  b.u = {0, 1, 0};
  b.v = {1, 0, 0};
  b.known = std::vector<Polygon2WithHoles>{{{{0, t0}, {4, t0}, {4, t1}, {0, t1}}, {}}};
  s.sections = {a, b};
  return s;
}
}  // namespace

/// A square region of label `l` in b's frame, s in [s0, s0 + 1], t in [t0, t0 + 1].
void add_b_region(SectionSet& s, Label l, double s0, double t0) {
  s.sections[1].regions.push_back({l, {{{s0, t0}, {s0 + 1, t0}, {s0 + 1, t0 + 1}, {s0, t0 + 1}}, {}}});
}

TEST(ValidateSections, SectionsOnOnePlaneMustAgreeWhereBothAreKnown) {
  // Touching along world x = 0: interiors disjoint, accepted.
  SectionSet ok = one_plane(-6, -2);
  add_b_region(ok, 1, 1, -5);
  EXPECT_NO_THROW(validate_sections(ok, "mem"));
  // Overlapping (world x in [-3, 1] against [0, 4]) with the same image there (label 0 on
  // both: a's triangle lies in x >= 1): accepted.
  SectionSet same = one_plane(-5, -1);
  EXPECT_NO_THROW(validate_sections(same, "mem"));
  // b's label-1 square at world x in [0.2, 0.8], y in [1, 2] is label 0 in a: refused,
  // naming both sections.
  SectionSet bad = one_plane(-5, -1);
  bad.sections[1].regions.push_back({1, {{{1, -1.8}, {2, -1.8}, {2, -1.2}, {1, -1.2}}, {}}});
  try {
    validate_sections(bad, "mem");
    FAIL() << "accepted";
  } catch (const InputError& e) {
    ASSERT_TRUE(e.section_id.has_value());
    EXPECT_EQ(*e.section_id, "b");
    EXPECT_EQ(e.field, "known");
    EXPECT_NE(e.problem.find("same plane as section 'a'"), std::string::npos) << e.what();
    EXPECT_NE(e.problem.find("known regions overlap and their images differ"), std::string::npos) << e.what();
  }
  // The same section twice in reflected frames (a's triangle mapped into b's (s, t) =
  // (y, x - 2)): identical images, accepted.
  SectionSet twice = one_plane(-2, 2);
  twice.sections[1].regions.push_back({1, {{{1, -1}, {1, 0}, {2, 0}}, {}}});
  EXPECT_NO_THROW(validate_sections(twice, "mem"));
  // A full section on the plane: its image must agree with b's on all of b's known region.
  SectionSet full = one_plane(-6, -2);
  full.sections[0].known.reset();
  EXPECT_NO_THROW(validate_sections(full, "mem"));  // label 0 on both
  add_b_region(full, 1, 1, -5);
  try {
    validate_sections(full, "mem");
    FAIL() << "accepted";
  } catch (const InputError& e) {
    EXPECT_NE(e.problem.find("'a' is a full section and their images differ"), std::string::npos) << e.what();
  }
  // The conflicting overlap on a plane one ulp higher is another plane: accepted (no tolerance).
  SectionSet apart = bad;
  apart.sections[1].origin.z = std::nextafter(1.0, 2.0);
  EXPECT_NO_THROW(validate_sections(apart, "mem"));
  // Same origin, axes turned by 90 degrees in the plane ((v, -u): u x v is the same
  // doubles); world (x, y) = (-t, s): s in [0, 1], t in [-1, 0] is the unit square inside
  // a's known, label 2 in b, 0 in a: refused.
  SectionSet turned = one_plane(-5, -1);
  turned.labels.push_back({2, "b", {0, 1, 0}});
  turned.sections[1].origin = {0, 0, 1};
  turned.sections[1].u = {0, 1, 0};
  turned.sections[1].v = {-1, 0, 0};
  turned.sections[1].known = std::vector<Polygon2WithHoles>{{{{0, -1}, {1, -1}, {1, 0}, {0, 0}}, {}}};
  turned.sections[1].regions.push_back({2, {{{0, -1}, {1, -1}, {1, 0}, {0, 0}}, {}}});
  EXPECT_THROW(validate_sections(turned, "mem"), InputError);
}

TEST(ValidateSections, ASelfIntersectionIsPlacedInTheSectionFrameAndInTheWorld) {
  // A bow tie crossing itself at (u, v) = (0, 0), in a section whose origin is (0.5, 0.5, 2):
  // the message gives both, and no "-0" (found by the session-9 sweep on a CSL bow tie).
  SectionSet s;
  s.labels = {{1, "a", {1, 0, 0}}};
  Section sec;
  sec.id = "bow";
  sec.origin = {0.5, 0.5, 2};
  sec.u = {1, 0, 0};
  sec.v = {0, 1, 0};
  sec.regions.push_back({1, {{{-0.5, -0.5}, {0.5, 0.5}, {0.5, -0.5}, {-0.5, 0.5}}, {}}});
  s.sections.push_back(sec);
  try {
    validate_sections(s, "bow.json");
    FAIL() << "accepted";
  } catch (const InputError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("crosses itself at (u, v) = (0, 0) (world 0.5, 0.5, 2)"), std::string::npos) << m;
    EXPECT_EQ(m.find("-0"), std::string::npos) << m;
  }
}
