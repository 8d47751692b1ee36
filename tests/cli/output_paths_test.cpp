// Output paths and input kinds a user gets wrong, through the CLI: an empty `-o` is a usage
// error; an output under a file, or in a folder that does not exist, is an input error naming
// the path, raised before the work; an input of no known kind names its file. Found by the
// session-9 robustness sweep (docs/evaluation.md): the messages were "filesystem error: ...",
// "input: ...", multi-line ITK text or "not valid JSON" for a volume ITK cannot read.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>

#include "common/run_cli.h"

namespace fs = std::filesystem;
using xsect::test::run_cli;

namespace {

std::string q(const fs::path& p) { return "'" + p.string() + "'"; }

/// One line on stderr, starting "xsect: error: " and containing every needle.
void expect_one_line_error(const xsect::test::CliResult& r, int code, std::vector<std::string> needles,
                           const std::string& what) {
  EXPECT_EQ(r.exit_code, code) << what << ": " << r.err;
  const std::string prefix = code == 2 ? "" : "xsect: error: ";
  EXPECT_EQ(r.err.rfind(prefix, 0), 0u) << what << ": " << r.err;
  if (code == 1) {
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << what << ": " << r.err;
  }
  for (const auto& n : needles) EXPECT_NE(r.err.find(n), std::string::npos) << what << ": " << r.err;
}

}  // namespace

TEST(OutputPaths, EmptyIsUsageAndUnderAFileIsAnInputErrorNamingThePathBeforeTheWork) {
  const fs::path d = xsect::test::fresh_dir("output_paths");
  const std::string csl = q(fs::path(XSECT_TESTDATA) / "sections" / "square.csl");
  std::ofstream(d / "afile") << "x";
  // A reconstruction to read and score.
  auto r = run_cli("-q phantom spheres --planes orthogonal --segments 8 -o " + q(d / "ph"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  r = run_cli("-q reconstruct " + q(d / "ph" / "sections.json") + " --fair none -o " + q(d / "rec"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::string rec = q(d / "rec"), truth = q(d / "ph" / "truth.json");

  const std::vector<std::pair<std::string, std::string>> commands = {
      {"convert", "convert " + csl + " OUT"},
      {"phantom", "phantom spheres -o OUT"},
      {"reconstruct", "reconstruct " + csl + " -o OUT"},
      {"fair", "fair " + rec + " -o OUT"},
      {"evaluate", "evaluate " + rec + " --truth " + truth + " --json OUT"},
      {"render", "render " + rec + " -o OUT"},
  };
  for (const auto& [name, cmd] : commands) {
    const auto at = cmd.find("OUT");
    r = run_cli("-q " + cmd.substr(0, at) + "''" + cmd.substr(at + 3));
    expect_one_line_error(r, 2, {"empty path"}, name + " -o ''");
    const fs::path under = d / "afile" / "out";
    r = run_cli("-q " + cmd.substr(0, at) + q(under) + cmd.substr(at + 3));
    expect_one_line_error(r, 1, {under.string()}, name + " under a file");
  }
  // The reconstruction is not even started (it would print progress and take time).
  r = run_cli("reconstruct " + q(d / "ph" / "sections.json") + " -o " + q(d / "afile" / "out"));
  EXPECT_EQ(r.err.find("%"), std::string::npos) << r.err;
  // A file in a missing folder, and render's VTK writer logs nothing of its own.
  r = run_cli("render " + rec + " -o " + q(d / "missing" / "p.png"));
  expect_one_line_error(r, 1, {"missing", "does not exist"}, "render into a missing folder");
  if (fs::is_directory("/proc/self")) {  // a folder nobody can create files in, even root
    r = run_cli("render " + rec + " -o /proc/xsect_picture.png");
    expect_one_line_error(r, 1, {"/proc/xsect_picture.png", "could not write the PNG file"}, "render into /proc");
  }
  // rasterize: the output must be a writable volume type.
  r = run_cli("rasterize " + rec + " --reference " + q(d / "x.nrrd") + " -o " + q(d / "labels.png"));
  expect_one_line_error(r, 2, {"expected a label volume file"}, "rasterize -o png");
  r = run_cli("rasterize " + rec + " --reference " + q(d / "x.nrrd") + " -o " + q(d / "labels.inr"));
  expect_one_line_error(r, 2, {"expected a label volume file"}, "rasterize -o inr");
  fs::remove_all(d);
}

TEST(InputKinds, AFileOfNoKnownKindIsNamedWithTheAcceptedKinds) {
  const fs::path d = xsect::test::fresh_dir("input_kinds");
  std::ofstream(d / "scan.dcm") << "not an image";
  auto r = run_cli("ingest " + q(d / "scan.dcm") + " -o " + q(d / "s.json"));
  expect_one_line_error(r, 1, {"scan.dcm", "not a frames manifest (.json) or a label volume", ".inr.gz"},
                        "ingest .dcm");
  r = run_cli("slice " + q(d / "scan.dcm") + " --planes orthogonal -o " + q(d / "fr"));
  expect_one_line_error(r, 1, {"scan.dcm", "not a label volume or a closed mesh", ".off"}, "slice .dcm");
  EXPECT_FALSE(fs::exists(d / "fr"));
  std::ofstream(d / "v.nrrd") << "NRRD0004\n";
  std::ofstream(d / "m.stl") << "solid m\nendsolid m\n";
  r = run_cli("slice " + q(d / "m.stl") + " " + q(d / "v.nrrd") + " --planes orthogonal -o " + q(d / "fr"));
  expect_one_line_error(r, 1, {"v.nrrd", "a label volume among several sources"}, "slice mesh + volume");
  // Sections without a single region: the core's error gets the file's name.
  std::ofstream(d / "empty.csl") << "CSLC\n1 2\n1 0 0 0 0 1 -2\n";
  r = run_cli("-q reconstruct " + q(d / "empty.csl") + " -o " + q(d / "rec"));
  expect_one_line_error(r, 1, {"empty.csl: field 'box'", "nothing to reconstruct"}, "reconstruct no regions");
  fs::remove_all(d);
}
