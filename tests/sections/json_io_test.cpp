// Sections JSON v1: write -> read is bit exact; parse errors name file, path and problem.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <limits>
#include <random>

#include "xsect/common/errors.h"
#include "xsect/sections/io.h"

using namespace xsect;
using namespace xsect::sections;

namespace {

std::uint64_t bits(double d) {
  std::uint64_t b;
  std::memcpy(&b, &d, sizeof b);
  return b;
}

/// Doubles that stress a formatter: random bit patterns (finite), subnormals, signed zeros,
/// extreme exponents, values next to powers of two.
double nasty_double(std::mt19937_64& rng) {
  static const double specials[] = {0.0,
                                    -0.0,
                                    std::numeric_limits<double>::denorm_min(),
                                    -std::numeric_limits<double>::denorm_min(),
                                    std::numeric_limits<double>::min(),
                                    std::nextafter(std::numeric_limits<double>::min(), 0.0),
                                    std::numeric_limits<double>::max(),
                                    -std::numeric_limits<double>::max(),
                                    std::numeric_limits<double>::epsilon(),
                                    1.0,
                                    std::nextafter(1.0, 2.0),
                                    0.1,
                                    1e300,
                                    1e-300,
                                    123456789012345678.0,
                                    5e-324};
  const auto k = rng() % 4;
  if (k == 0) return specials[rng() % (sizeof specials / sizeof specials[0])];
  for (;;) {
    const std::uint64_t b = rng();
    double d;
    std::memcpy(&d, &b, sizeof d);
    if (std::isfinite(d)) return d;
  }
}

SectionSet random_set(std::mt19937_64& rng) {
  auto d = [&] { return nasty_double(rng); };
  auto p2 = [&] { return Point2{d(), d()}; };
  auto p3 = [&] { return Point3{d(), d(), d()}; };
  auto ring = [&](int n) {
    Ring2 r;
    for (int i = 0; i < n; ++i) r.push_back(p2());
    return r;
  };
  SectionSet s;
  s.labels = {{1, "vessel \"quoted\" \\ ünïcode", {d(), d(), d()}}, {7, "", {0, 1, 0.25}}};
  s.box = Box3{p3(), p3()};
  for (int i = 0; i < 3; ++i) {
    Section sec;
    sec.id = "s" + std::to_string(i);
    sec.origin = p3();
    sec.u = p3();
    sec.v = p3();
    if (i == 1) sec.known = std::vector<Polygon2WithHoles>{{ring(5), {ring(3), ring(4)}}};
    for (int j = 0; j < 3; ++j) sec.regions.push_back({j == 2 ? 7 : 1, {ring(4 + j), j ? std::vector<Ring2>{ring(3)} : std::vector<Ring2>{}}});
    s.sections.push_back(sec);
  }
  return s;
}

void expect_same_bits(const Ring2& a, const Ring2& b) {
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(bits(a[i].x), bits(b[i].x));
    EXPECT_EQ(bits(a[i].y), bits(b[i].y));
  }
}
void expect_same_bits(const Point3& a, const Point3& b) {
  EXPECT_EQ(bits(a.x), bits(b.x));
  EXPECT_EQ(bits(a.y), bits(b.y));
  EXPECT_EQ(bits(a.z), bits(b.z));
}
void expect_same_bits(const Polygon2WithHoles& a, const Polygon2WithHoles& b) {
  expect_same_bits(a.outer, b.outer);
  ASSERT_EQ(a.holes.size(), b.holes.size());
  for (std::size_t i = 0; i < a.holes.size(); ++i) expect_same_bits(a.holes[i], b.holes[i]);
}

void expect_same_bits(const SectionSet& a, const SectionSet& b) {
  EXPECT_EQ(a.units, b.units);
  ASSERT_EQ(a.labels.size(), b.labels.size());
  for (std::size_t i = 0; i < a.labels.size(); ++i) {
    EXPECT_EQ(a.labels[i].id, b.labels[i].id);
    EXPECT_EQ(a.labels[i].name, b.labels[i].name);
    for (int k = 0; k < 3; ++k) EXPECT_EQ(bits(a.labels[i].color[k]), bits(b.labels[i].color[k]));
  }
  ASSERT_EQ(a.box.has_value(), b.box.has_value());
  if (a.box) {
    expect_same_bits(a.box->min, b.box->min);
    expect_same_bits(a.box->max, b.box->max);
  }
  ASSERT_EQ(a.sections.size(), b.sections.size());
  for (std::size_t i = 0; i < a.sections.size(); ++i) {
    const Section& x = a.sections[i];
    const Section& y = b.sections[i];
    EXPECT_EQ(x.id, y.id);
    expect_same_bits(x.origin, y.origin);
    expect_same_bits(x.u, y.u);
    expect_same_bits(x.v, y.v);
    ASSERT_EQ(x.known.has_value(), y.known.has_value());
    if (x.known) {
      ASSERT_EQ(x.known->size(), y.known->size());
      for (std::size_t j = 0; j < x.known->size(); ++j) expect_same_bits((*x.known)[j], (*y.known)[j]);
    }
    ASSERT_EQ(x.regions.size(), y.regions.size());
    for (std::size_t j = 0; j < x.regions.size(); ++j) {
      EXPECT_EQ(x.regions[j].label, y.regions[j].label);
      expect_same_bits(x.regions[j].shape, y.regions[j].shape);
    }
  }
}

std::string message_of(const std::string& text) {
  try {
    parse_sections_json(text, "doc.json");
  } catch (const InputError& e) {
    return e.what();
  }
  return "(no error)";
}

const char* kMinimal =
    R"({"format": "xsect-sections", "version": 1, "units": "mm",
        "labels": [{"id": 1, "name": "a", "color": [1, 0, 0]}],
        "sections": [{"id": "s0", "origin": [0, 0, 0], "u": [1, 0, 0], "v": [0, 1, 0],
                      "regions": [{"label": 1, "outer": [[0, 0], [1, 0], [0, 1]]}]}]})";

}  // namespace

TEST(SectionsJson, WriteThenReadIsBitExactForNastyDoubles) {
  std::mt19937_64 rng(20240613);
  for (int round = 0; round < 50; ++round) {
    const SectionSet s = random_set(rng);
    const SectionSet back = parse_sections_json(sections_to_json(s), "mem");
    expect_same_bits(s, back);
    if (HasFatalFailure() || HasNonfatalFailure()) break;
  }
}

TEST(SectionsJson, NegativeZeroAndSubnormalSurviveAFileRoundTrip) {
  SectionSet s;
  Section sec;
  sec.id = "z";
  sec.origin = {-0.0, std::numeric_limits<double>::denorm_min(), -1e-310};
  sec.regions.push_back({0, {{{-0.0, 0.0}, {1, 0}, {0, 1}}, {}}});
  s.sections.push_back(sec);
  const std::string path = testing::TempDir() + "xsect_roundtrip.json";
  write_sections_json(s, path);
  const SectionSet back = read_sections_json(path);
  expect_same_bits(s, back);
  EXPECT_TRUE(std::signbit(back.sections[0].origin.x));
  EXPECT_TRUE(std::signbit(back.sections[0].regions[0].shape.outer[0].x));
  std::remove(path.c_str());
}

TEST(SectionsJson, ReadsOptionalFieldsAsAbsent) {
  const SectionSet s = parse_sections_json(kMinimal, "doc.json");
  ASSERT_EQ(s.sections.size(), 1u);
  EXPECT_FALSE(s.box.has_value());
  EXPECT_FALSE(s.sections[0].known.has_value());
  EXPECT_TRUE(s.sections[0].regions[0].shape.holes.empty());
  ASSERT_NE(s.find_label(1), nullptr);
  EXPECT_EQ(s.find_label(1)->color[0], 1.0);
}

TEST(SectionsJson, RejectsWrongFormatAndVersion) {
  EXPECT_NE(message_of(R"({"format": "other", "version": 1, "sections": []})").find("field 'format'"),
            std::string::npos);
  const std::string m = message_of(R"({"format": "xsect-sections", "version": 2, "sections": []})");
  EXPECT_NE(m.find("doc.json"), std::string::npos) << m;
  EXPECT_NE(m.find("field 'version'"), std::string::npos) << m;
}

TEST(SectionsJson, RejectsMissingFieldNamingTheJsonPath) {
  std::string t = kMinimal;
  t.replace(t.find("\"v\": [0, 1, 0],"), std::strlen("\"v\": [0, 1, 0],"), "");
  const std::string m = message_of(t);
  EXPECT_NE(m.find("section 's0'"), std::string::npos) << m;
  EXPECT_NE(m.find("field 'sections[0].v'"), std::string::npos) << m;
  EXPECT_NE(m.find("missing"), std::string::npos) << m;
}

TEST(SectionsJson, RejectsWrongArityNamingTheVertex) {
  std::string t = kMinimal;
  t.replace(t.find("[1, 0], [0, 1]"), std::strlen("[1, 0], [0, 1]"), "[1, 0], [0, 1, 2]");
  const std::string m = message_of(t);
  EXPECT_NE(m.find("field 'sections[0].regions[0].outer[2]'"), std::string::npos) << m;
  EXPECT_NE(m.find("expected 2 numbers, got 3"), std::string::npos) << m;
}

TEST(SectionsJson, RejectsWrongTypes) {
  std::string t = kMinimal;
  t.replace(t.find("\"label\": 1"), std::strlen("\"label\": 1"), "\"label\": \"one\"");
  std::string m = message_of(t);
  EXPECT_NE(m.find("field 'sections[0].regions[0].label'"), std::string::npos) << m;
  t = kMinimal;
  t.replace(t.find("\"origin\": [0, 0, 0]"), std::strlen("\"origin\": [0, 0, 0]"),
            "\"origin\": [0, \"0\", 0]");
  m = message_of(t);
  EXPECT_NE(m.find("field 'sections[0].origin[1]'"), std::string::npos) << m;
  EXPECT_NE(m.find("expected a number, got a string"), std::string::npos) << m;
}

TEST(SectionsJson, RejectsNonFiniteNumbersNamingTheJsonPath) {
  for (const char* lit : {"1e999", "-1e999", "NaN", "Infinity", "-Infinity", "nan"}) {
    std::string t = kMinimal;
    t.replace(t.find("[1, 0], [0, 1]"), std::strlen("[1, 0], [0, 1]"),
              std::string("[") + lit + ", 0], [0, 1]");
    const std::string m = message_of(t);
    EXPECT_NE(m.find("doc.json"), std::string::npos) << m;
    EXPECT_NE(m.find("field 'sections[0].regions[0].outer[1][0]'"), std::string::npos) << m;
    EXPECT_NE(m.find("line 4"), std::string::npos) << m;
  }
  EXPECT_NE(message_of(R"({"format": "xsect-sections", "version": 1, "sections": [{"id": "a", "origin": [1e999, 0, 0]}]})")
                .find("overflow"),
            std::string::npos);
}

TEST(SectionsJson, WritingNonFiniteOrToAnUnwritablePathFails) {
  SectionSet s = parse_sections_json(kMinimal, "doc.json");
  EXPECT_THROW(write_sections_json(s, "/nonexistent-dir/x/y.json"), InputError);
  s.sections[0].origin.x = std::numeric_limits<double>::quiet_NaN();
  try {
    write_sections_json(s, testing::TempDir() + "xsect_nan.json");
    FAIL() << "NaN written";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("sections[0].origin"), std::string::npos) << e.what();
  }
}
