// xsect::sections::crossing_agreement (crossings.h): the labels two crossing sections show
// along their common line. Hand-made pairs whose agreement is known by construction.
#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "xsect/sections/crossings.h"
#include "xsect/sections/io.h"

namespace xsect::sections {
namespace {

Ring2 rect(double x0, double y0, double x1, double y1) { return {{x0, y0}, {x1, y0}, {x1, y1}, {x0, y1}}; }

// Section A: the plane z = 0 (u = x, v = y) with a labelled rectangle; section B: the plane
// y = 0 (u = x, v = z) with another. Their common line is the x axis, where A's region covers
// x in [ax0, ax1] and B's x in [bx0, bx1].
SectionSet pair(double ax0, double ax1, Label la, double bx0, double bx1, Label lb) {
  SectionSet s;
  s.labels = {{1, "one", {1, 0, 0}}, {2, "two", {0, 1, 0}}};
  auto section = [](const char* id, const Vector3& v, Label l, double x0, double x1) {
    Section c;
    c.id = id;
    c.u = {1, 0, 0};
    c.v = v;
    c.regions.push_back({l, {rect(x0, -1, x1, 1), {}}});
    return c;
  };
  s.sections = {section("A", {0, 1, 0}, la, ax0, ax1), section("B", {0, 0, 1}, lb, bx0, bx1)};
  return s;
}

TEST(CrossingAgreement, SectionsOfOneBoxAgree) {
  const CrossingReport r = crossing_agreement(pair(-1, 1, 1, -1, 1, 1));
  EXPECT_EQ(r.pairs, 1u);
  EXPECT_EQ(r.pairs_disagreeing, 0u);
  EXPECT_DOUBLE_EQ(r.shared_mm, 2.0);  // full planes: between the first and last crossing
  EXPECT_EQ(r.disagree_mm, 0.0);
  EXPECT_TRUE(r.worst.empty());
}

TEST(CrossingAgreement, AContourOffTheOtherSectionsDisagreesOverTheGap) {
  const CrossingReport r = crossing_agreement(pair(-1, 1, 1, -1, 1.5, 1));
  EXPECT_EQ(r.pairs_disagreeing, 1u);
  EXPECT_NEAR(r.shared_mm, 2.5, 1e-12);
  EXPECT_NEAR(r.disagree_mm, 0.5, 1e-12);
  EXPECT_NEAR(r.longest_mm, 0.5, 1e-12);
  ASSERT_EQ(r.worst.size(), 1u);
  EXPECT_EQ(r.worst[0].a, 0u);
  EXPECT_EQ(r.worst[0].b, 1u);
  // Both ends off: two stretches, the longest one counted as such.
  const CrossingReport r2 = crossing_agreement(pair(-1, 1, 1, -1.25, 1.5, 1));
  EXPECT_NEAR(r2.disagree_mm, 0.75, 1e-12);
  EXPECT_NEAR(r2.longest_mm, 0.5, 1e-12);
}

TEST(CrossingAgreement, DifferentLabelsOnTheSameStretchDisagree) {
  const CrossingReport r = crossing_agreement(pair(-1, 1, 1, -1, 1, 2));
  EXPECT_NEAR(r.disagree_mm, 2.0, 1e-12);
  EXPECT_NEAR(r.longest_mm, 2.0, 1e-12);
}

TEST(CrossingAgreement, OnlyWhereBothSectionsAreKnownCounts) {
  // A known only for x in [-3, 1.2]: of B's extra stretch (1, 1.5) only (1, 1.2) counts.
  SectionSet s = pair(-1, 1, 1, -1, 1.5, 1);
  s.sections[0].known = std::vector<Polygon2WithHoles>{{rect(-3, -3, 1.2, 3), {}}};
  const CrossingReport r = crossing_agreement(s);
  EXPECT_NEAR(r.disagree_mm, 0.2, 1e-12);
  EXPECT_NEAR(r.shared_mm, 4.2, 1e-12);  // [-3, 1.2], A's known part (B is a full plane)
  // A hole in A's region over the common line: label 0 there on A, 1 on B.
  SectionSet h = pair(-2, 2, 1, -2, 2, 1);
  h.sections[0].regions[0].shape.holes = {rect(-0.5, -0.5, 0.5, 0.5)};
  EXPECT_NEAR(crossing_agreement(h).disagree_mm, 1.0, 1e-12);
}

TEST(CrossingAgreement, ParallelSectionsHaveNoCommonLine) {
  SectionSet s = pair(-1, 1, 1, -1, 2, 1);
  s.sections[1].v = {0, 1, 0};
  s.sections[1].origin = {0, 0, 1};
  const CrossingReport r = crossing_agreement(s);
  EXPECT_EQ(r.pairs, 0u);
  EXPECT_EQ(r.disagree_mm, 0.0);
}

// Runs `xsect ARGS` (stdout discarded); false if it failed, else its stderr in `err`.
bool run_xsect(const std::string& args, const std::filesystem::path& err_file, std::string& err) {
  const std::string cmd = std::string(XSECT_CLI) + " " + args + " > /dev/null 2> '" + err_file.string() + "'";
  const int rc = std::system(cmd.c_str());
  std::ifstream in(err_file);
  std::stringstream ss;
  ss << in.rdbuf();
  err = ss.str();
  return rc == 0;
}

// `xsect reconstruct` and `xsect convert` say it (a note naming the worst pair), reconstruct
// records it in report.json; agreeing sections get no such note.
TEST(CrossingAgreement, ReconstructAndConvertNoteADisagreement) {
  namespace fs = std::filesystem;
  const fs::path d = fs::path(testing::TempDir()) / "xsect_crossings_cli";
  fs::remove_all(d);
  fs::create_directories(d);
  auto q = [](const fs::path& p) { return "'" + p.string() + "'"; };
  write_sections_json(pair(-1, 1, 1, -1, 1.5, 1), (d / "in.json").string());
  std::string err;
  ASSERT_TRUE(run_xsect("reconstruct " + q(d / "in.json") + " -o " + q(d / "out") + " --fair none", d / "err", err))
      << err;
  EXPECT_NE(err.find("1 of 1 pairs of crossing sections disagree"), std::string::npos) << err;
  EXPECT_NE(err.find("'A' and 'B', 0.5 mm"), std::string::npos) << err;
  std::ifstream rj(d / "out" / "report.json");
  const auto rep = nlohmann::json::parse(rj);
  EXPECT_EQ(rep.at("crossings").at("pairs_disagreeing"), 1);
  EXPECT_NEAR(rep["crossings"]["disagree_mm"].get<double>(), 0.5, 1e-12);
  EXPECT_EQ(rep["crossings"]["worst"][0]["a"], "A");
  // The pinched reconstruction is still valid and interpolates both contours.
  EXPECT_TRUE(run_xsect("validate " + q(d / "out") + " --sections " + q(d / "out" / "sections.json"), d / "err", err))
      << err;
  ASSERT_TRUE(run_xsect("convert " + q(d / "in.json") + " " + q(d / "c.json"), d / "err", err)) << err;
  EXPECT_NE(err.find("1 of 1 pairs of crossing sections disagree"), std::string::npos) << err;
  write_sections_json(pair(-1, 1, 1, -1, 1, 1), (d / "ok.json").string());
  ASSERT_TRUE(run_xsect("convert " + q(d / "ok.json") + " " + q(d / "c2.json"), d / "err", err)) << err;
  EXPECT_EQ(err.find("crossing sections"), std::string::npos) << err;
}

}  // namespace
}  // namespace xsect::sections
