// `xsect convert IN OUT` run the way users run it: exit 0 and a valid file for good input,
// exit 1 with one line on stderr for bad input, exit 2 for bad usage.
#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>
#include <sstream>
#include <sys/wait.h>

#include "xsect/sections/io.h"

namespace {

struct CliRun {
  int code;
  std::string err;
};

CliRun run_cli(const std::string& args) {
  // One stderr file per test: ctest runs the tests of this binary in parallel.
  const std::string err_path = testing::TempDir() + "xsect_convert_stderr_" +
                               testing::UnitTest::GetInstance()->current_test_info()->name() + ".txt";
  const std::string cmd = std::string(XSECT_CLI) + " " + args + " 2> " + err_path + " > /dev/null";
  const int status = std::system(cmd.c_str());
  std::ifstream in(err_path);
  std::stringstream ss;
  ss << in.rdbuf();
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, ss.str()};
}

std::string td(const std::string& rel) { return std::string(XSECT_TESTDATA) + "/" + rel; }

}  // namespace

TEST(ConvertCli, ConvertsCslToValidSectionsJson) {
  const std::string out = testing::TempDir() + "xsect_convert_heart.json";
  const CliRun r = run_cli("convert " + td("sections/Heart-simplified.csl") + " " + out);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.err.find("note: "), std::string::npos) << r.err;  // deviation note
  const auto s = xsect::sections::read_sections_json(out);
  EXPECT_EQ(s.sections.size(), 2u);
  std::remove(out.c_str());
}

TEST(ConvertCli, ConvertsContourAndQuietSilencesNotes) {
  const std::string out = testing::TempDir() + "xsect_convert_knot.json";
  const CliRun r = run_cli("--quiet convert " + td("sections/knot.contour") + " " + out);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(r.err.empty()) << r.err;
  EXPECT_EQ(xsect::sections::read_sections_json(out).sections.size(), 6u);
  std::remove(out.c_str());
}

TEST(ConvertCli, BadInputExitsOneWithOneLineOnStderr) {
  const std::string out = testing::TempDir() + "xsect_convert_bad.json";
  const CliRun r = run_cli("convert " + td("bad/overlapping_regions.json") + " " + out);
  EXPECT_EQ(r.code, 1);
  ASSERT_FALSE(r.err.empty());
  EXPECT_EQ(r.err.find('\n'), r.err.size() - 1) << r.err;
  EXPECT_NE(r.err.find("section 's0'"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("regions[0]"), std::string::npos) << r.err;
  std::ifstream written(out);
  EXPECT_FALSE(written.good()) << "no output on error";
}

TEST(ConvertCli, UnwritableOutputExitsOne) {
  const CliRun r = run_cli("convert " + td("sections/square.csl") + " /nonexistent-dir/out.json");
  EXPECT_EQ(r.code, 1) << r.err;
  EXPECT_NE(r.err.find("/nonexistent-dir/out.json"), std::string::npos) << r.err;
}

TEST(ConvertCli, BadUsageExitsTwo) {
  EXPECT_EQ(run_cli("convert").code, 2);
  EXPECT_EQ(run_cli("convert " + td("sections/square.csl")).code, 2);
  EXPECT_EQ(run_cli("convert /no/such/file.csl out.json").code, 2);
  EXPECT_EQ(run_cli("convert --no-such-flag a b").code, 2);
  const CliRun help = run_cli("convert --help");
  EXPECT_EQ(help.code, 0);
}
