// CSL and .contour readers: every real file loads and passes validation; malformed files
// are refused with file, line or plane/edge; read_sections_any dispatches on extension.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>

#include "xsect/common/errors.h"
#include "xsect/sections/io.h"
#include "xsect/sections/validate.h"

using namespace xsect;
using namespace xsect::sections;
namespace fs = std::filesystem;

namespace {

std::string testdata(const std::string& rel) { return std::string(XSECT_TESTDATA) + "/" + rel; }

std::vector<std::string> shared_files(const std::string& dir, const std::string& ext) {
  std::vector<std::string> out;
  const fs::path d = fs::path(XSECT_SHARED_DATA) / dir;
  if (!fs::is_directory(d)) return out;
  for (const auto& e : fs::directory_iterator(d))
    if (e.path().extension() == ext) out.push_back(e.path().string());
  std::sort(out.begin(), out.end());
  return out;
}

void expect_loads_and_validates(const std::string& path) {
  SCOPED_TRACE(path);
  ReadNotes notes;
  SectionSet s = read_sections_any(path, &notes);
  ASSERT_FALSE(s.sections.empty());
  EXPECT_FALSE(s.labels.empty());
  for (const auto& sec : s.sections) {
    EXPECT_FALSE(sec.known.has_value()) << sec.id;  // full sections
    EXPECT_NEAR(norm(sec.u), 1.0, 1e-15);
    EXPECT_NEAR(dot(sec.u, sec.v), 0.0, 1e-15);
  }
  ASSERT_NO_THROW(validate_sections(s, path, &notes));
  EXPECT_GT(count_vertices(s), 0u);
  for (const auto& m : notes.messages) std::cout << "  note: " << m << "\n";
}

std::string error_of(const std::string& path) {
  try {
    SectionSet s = read_sections_any(path);
    validate_sections(s, path);
  } catch (const InputError& e) {
    return e.what();
  }
  return "(no error)";
}

}  // namespace

TEST(ReadCsl, HeartSimplifiedLoadsAndValidates) {
  expect_loads_and_validates(testdata("sections/Heart-simplified.csl"));
}

TEST(ReadCsl, SquareGetsCanonicalFrameOnItsPlaneAndOneLabel) {
  ReadNotes notes;
  const SectionSet s = read_csl(testdata("sections/square.csl"), &notes);
  ASSERT_EQ(s.sections.size(), 1u);
  const Section& sec = s.sections[0];
  EXPECT_EQ(sec.id, "plane1");
  EXPECT_EQ(sec.normal().z, 1.0);
  EXPECT_EQ(sec.origin.z, 2.0);
  ASSERT_EQ(sec.regions.size(), 1u);
  EXPECT_EQ(sec.regions[0].label, 1);
  EXPECT_NEAR(std::fabs(signed_area(sec.regions[0].shape.outer)), 1.0, 1e-15);
  ASSERT_EQ(s.labels.size(), 1u);
  EXPECT_EQ(s.labels[0].name, "label 1");
  // Its vertices lie exactly on the plane: nothing was projected, so no projection note.
  for (const std::string& m : notes.messages) EXPECT_EQ(m.find("projected"), std::string::npos) << m;
}

TEST(ReadCsl, EveryRealFileLoadsAndValidates) {
  const auto files = shared_files("contours_csl", ".csl");
  if (files.empty()) GTEST_SKIP() << "no " << XSECT_SHARED_DATA << "/contours_csl";
  EXPECT_GE(files.size(), 12u);
  for (const auto& f : files) expect_loads_and_validates(f);
}

TEST(ReadCsl, ParallelPlanesGetIdenticalAxes) {
  const auto files = shared_files("contours_csl", ".csl");
  if (files.empty()) GTEST_SKIP();
  const SectionSet s = read_csl(std::string(XSECT_SHARED_DATA) + "/contours_csl/eight_15_from_mesh.csl");
  for (const auto& sec : s.sections) {
    EXPECT_EQ(sec.u, s.sections[0].u) << sec.id;
    EXPECT_EQ(sec.v, s.sections[0].v) << sec.id;
  }
}

TEST(ReadCsl, RefusesMalformedFilesNamingFileAndLine) {
  const std::pair<const char*, const char*> cases[] = {
      {"bad/truncated.csl", "file ends early"},
      {"bad/vertex_index_out_of_range.csl", "vertex index = 4 out of range"},
      {"bad/zero_normal.csl", "plane normal"},
      {"bad/non_finite_vertex.csl", "not finite"},
      {"bad/component_count_too_large.csl", "file ends early"}};
  for (const auto& [file, what] : cases) {
    const std::string m = error_of(testdata(file));
    EXPECT_NE(m.find(file), std::string::npos) << m;
    EXPECT_NE(m.find("line "), std::string::npos) << m;
    EXPECT_NE(m.find(what), std::string::npos) << m;
  }
}

TEST(ReadContour, KnotLoadsAndValidates) { expect_loads_and_validates(testdata("sections/knot.contour")); }

TEST(ReadContour, SquareFaceGetsTheLabelOnTheLeftOfItsEdges) {
  const SectionSet s = read_contour(testdata("sections/square.contour"));
  ASSERT_EQ(s.sections.size(), 1u);
  ASSERT_EQ(s.sections[0].regions.size(), 1u);
  EXPECT_EQ(s.sections[0].regions[0].label, 1);
  EXPECT_EQ(s.sections[0].regions[0].shape.outer.size(), 4u);
}

TEST(ReadContour, EveryRealFileLoadsAndValidates) {
  auto files = shared_files("contours_ctr", ".contour");
  const auto more = shared_files("contours_csl", ".contour");
  files.insert(files.end(), more.begin(), more.end());
  if (files.empty()) GTEST_SKIP() << "no " << XSECT_SHARED_DATA << "/contours_ctr";
  EXPECT_GE(files.size(), 9u);
  for (const auto& f : files) expect_loads_and_validates(f);
}

TEST(ReadContour, SameShapeAsTheCslOfTheSameSlices) {
  const std::string d = std::string(XSECT_SHARED_DATA) + "/contours_csl/eight_15_from_mesh";
  if (!fs::exists(d + ".csl")) GTEST_SKIP();
  SectionSet a = read_csl(d + ".csl"), b = read_contour(d + ".contour");
  validate_sections(a, "csl");
  validate_sections(b, "contour");
  ASSERT_EQ(a.sections.size(), b.sections.size());
  for (std::size_t i = 0; i < a.sections.size(); ++i) {
    double area_a = 0, area_b = 0;
    for (const auto& r : a.sections[i].regions) area_a += signed_area(r.shape.outer);
    for (const auto& r : b.sections[i].regions) area_b += signed_area(r.shape.outer);
    EXPECT_NEAR(area_a, area_b, 1e-6 * std::fabs(area_a)) << i;
    EXPECT_NEAR(dot(a.sections[i].origin - b.sections[i].origin, a.sections[i].normal()), 0.0, 1e-9);
  }
}

TEST(ReadContour, RefusesInconsistentLabelsNamingPlaneAndEdge) {
  std::string m = error_of(testdata("bad/inconsistent_edge_labels.contour"));
  EXPECT_NE(m.find("section 'plane1'"), std::string::npos) << m;
  EXPECT_NE(m.find("edges["), std::string::npos) << m;
  EXPECT_NE(m.find("inconsistent labels"), std::string::npos) << m;
  m = error_of(testdata("bad/outside_not_background.contour"));
  EXPECT_NE(m.find("section 'plane1'"), std::string::npos) << m;
  EXPECT_NE(m.find("expected 0"), std::string::npos) << m;
  m = error_of(testdata("bad/truncated.contour"));
  EXPECT_NE(m.find("file ends early"), std::string::npos) << m;
}

TEST(ReadSectionsAny, DispatchesOnExtensionAndRefusesOthers) {
  EXPECT_EQ(read_sections_any(testdata("sections/square.csl")).sections.size(), 1u);
  EXPECT_EQ(read_sections_any(testdata("sections/repairable.json")).sections.size(), 2u);
  const std::string m = error_of(testdata("README.md"));
  EXPECT_NE(m.find("unsupported extension '.md'"), std::string::npos) << m;
}
