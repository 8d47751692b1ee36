// End-to-end: what users run. phantom -> reconstruct -> validate -> render, through the CLI.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "common/run_cli.h"

namespace fs = std::filesystem;
using xsect::test::run_cli;

namespace {

std::string q(const fs::path& p) { return "'" + p.string() + "'"; }

class PhantomPipeline : public ::testing::TestWithParam<std::string> {};

}  // namespace

TEST_P(PhantomPipeline, ReconstructsValidatesAndRendersThroughTheCli) {
  const std::string family = GetParam();
  const fs::path dir = xsect::test::fresh_dir("pipeline_" + family);
  // The fan family at its default size (14 frames, ~50 s) runs in the slow core tests.
  const std::string size = family == "fan" ? " --count 4 --segments 12" : "";
  auto r = run_cli("phantom spheres --planes " + family + size + " -o " + q(dir / "phantom"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  r = run_cli("-q reconstruct " + q(dir / "phantom" / "sections.json") + " -o " + q(dir / "rec") +
              " --format stl,ply");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  r = run_cli("validate " + q(dir / "rec") + " --sections " + q(dir / "phantom" / "sections.json"));
  EXPECT_EQ(r.exit_code, 0) << r.out << r.err;
  EXPECT_NE(r.out.find("valid:"), std::string::npos) << r.out;

  const auto report = nlohmann::json::parse(xsect::test::slurp(dir / "rec" / "report.json"));
  const auto& t1 = report.at("table1");
  EXPECT_GT(t1.at("sections").get<int>(), 0);
  EXPECT_GT(t1.at("output_triangles").get<int>(), 0);
  EXPECT_GT(t1.at("arrangement_cells").get<int>(), 0);

  r = run_cli("render " + q(dir / "rec") + " -o " + q(dir / "picture.png") +
              " --sections --width 320 --height 240");
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(fs::exists(dir / "picture.png"));
  fs::remove_all(dir);
}

INSTANTIATE_TEST_SUITE_P(Families, PhantomPipeline,
                         ::testing::Values("parallel", "oblique", "orthogonal", "fan"));

TEST(Cli, EverySubcommandTakesQuietAfterItsName) {
  for (const char* sub : {"convert", "phantom", "slice", "ingest", "reconstruct", "fair", "validate", "evaluate", "render"}) {
    const auto r = run_cli(std::string(sub) + " --help");
    EXPECT_EQ(r.exit_code, 0) << sub;
    EXPECT_NE(r.out.find("-q,--quiet"), std::string::npos) << sub;
  }
  const fs::path dir = xsect::test::fresh_dir("cli_quiet");
  const auto r = run_cli("phantom spheres --planes parallel --count 2 -o " + (dir / "ph").string() + " -q");
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.err, "");
}

TEST(Cli, ListsOnlyRealSubcommandsAndMapsErrorsToExitCodes) {
  auto r = run_cli("--help");
  EXPECT_EQ(r.exit_code, 0);
  for (const char* sub : {"convert", "phantom", "reconstruct", "validate", "render"})
    EXPECT_NE(r.out.find(std::string("  ") + sub), std::string::npos) << sub;
  r = run_cli("");
  EXPECT_EQ(r.exit_code, 2);
  r = run_cli("no-such-command");
  EXPECT_EQ(r.exit_code, 2);
  r = run_cli("reconstruct /nonexistent/file.json -o /tmp/x");
  EXPECT_EQ(r.exit_code, 2);  // CLI11 checks the file exists: usage error
  const fs::path dir = xsect::test::fresh_dir("cli_bad_input");
  {
    std::ofstream f(dir / "bad.json");
    f << "{\"format\": \"xsect-sections\", \"version\": 1, \"sections\": [";
  }
  r = run_cli("reconstruct " + q(dir / "bad.json") + " -o " + q(dir / "out"));
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("bad.json"), std::string::npos) << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
}
