// The written output does not depend on the process: the same sections give the same bytes
// whatever the working directory, the spelling of the input path (which changes the heap
// layout, and so every address) or the thread count (docs/core.md, determinism).
#include <gtest/gtest.h>

#include <filesystem>
#include <nlohmann/json.hpp>
#include <set>
#include <string>

#include "common/run_cli.h"

namespace fs = std::filesystem;
using xsect::test::run_cli;

namespace {

std::string q(const fs::path& p) { return "'" + p.string() + "'"; }

/// The regular files of `dir`, by name.
std::set<std::string> files_of(const fs::path& dir) {
  std::set<std::string> out;
  for (const auto& e : fs::directory_iterator(dir))
    if (e.is_regular_file()) out.insert(e.path().filename().string());
  return out;
}

}  // namespace

// The fan 3 phantom's outputs (exact and light-faired) failed the validator's winding rule
// (2026-12-14) until the rounding repair removed inverted pockets (docs/core.md "Known
// failures": triangles 519 and 797 of the exact partition bounded a pocket turned inside out).
TEST(Determinism, SameBytesAcrossWorkingDirectoriesPathSpellingsAndThreads) {
  const fs::path dir = xsect::test::fresh_dir("determinism");
  // Oblique planes and a partial fan: before the fix, the convex decomposition of the
  // section images followed the heap addresses of CGAL's triangulation faces, and the
  // oblique set gave other triangle orders (other bytes in 11 of 16 files) when read by a
  // relative path from the phantom's folder than by its absolute path.
  for (const std::string family : {"oblique --count 4 --segments 12", "fan --count 3 --segments 8"}) {
    SCOPED_TRACE(family);
    const fs::path ph = dir / "phantom";
    fs::remove_all(ph);
    auto r = run_cli("phantom spheres --planes " + family + " -o " + q(ph));
    ASSERT_EQ(r.exit_code, 0) << r.err;
    // Default fairing (light), all formats: every stage and every writer is covered.
    const std::string opts = " --format stl,ply,obj,vtp -q";
    fs::remove_all(dir / "a");
    fs::remove_all(dir / "b");
    fs::remove_all(dir / "c");
    r = run_cli("reconstruct sections.json -o ../a --threads 1" + opts, ph);
    ASSERT_EQ(r.exit_code, 0) << r.err;
    r = run_cli("reconstruct " + q(dir / "." / "phantom" / ".." / "phantom" / "sections.json") + " -o " +
                    q(dir / "b") + " --threads 2" + opts);
    ASSERT_EQ(r.exit_code, 0) << r.err;
    r = run_cli("reconstruct phantom/sections.json -o c --threads 1 --fair none" + opts, dir);
    ASSERT_EQ(r.exit_code, 0) << r.err;
    r = run_cli("validate " + q(dir / "a") + " --sections " + q(ph / "sections.json"));
    EXPECT_EQ(r.exit_code, 0) << r.out << r.err;
    EXPECT_NE(r.out.find("valid:"), std::string::npos) << r.out;
    r = run_cli("validate " + q(dir / "c") + " --sections " + q(ph / "sections.json"));
    EXPECT_EQ(r.exit_code, 0) << r.out << r.err;

    const std::set<std::string> names = files_of(dir / "a");
    ASSERT_EQ(names, files_of(dir / "b"));
    EXPECT_GT(names.size(), 4u);
    for (const std::string& name : names) {
      if (name == "report.json") continue;  // holds the command line and the timings
      EXPECT_TRUE(xsect::test::slurp(dir / "a" / name) == xsect::test::slurp(dir / "b" / name)) << name;
    }
    // The report's numbers other than times and paths are the same too.
    const auto ra = nlohmann::json::parse(xsect::test::slurp(dir / "a" / "report.json"));
    const auto rb = nlohmann::json::parse(xsect::test::slurp(dir / "b" / "report.json"));
    for (const char* k : {"arrangement_cells", "label_cells", "output_triangles", "output_vertices", "overlays", "pieces"})
      EXPECT_EQ(ra["table1"][k], rb["table1"][k]) << k;
    EXPECT_EQ(ra["labels"], rb["labels"]);
    EXPECT_EQ(ra["rounding"], rb["rounding"]);

    // The exact partition (--fair none) twice from the same folder, other thread count.
    fs::remove_all(dir / "d");
    r = run_cli("reconstruct " + q(ph / "sections.json") + " -o " + q(dir / "d") + " --threads 2 --fair none" + opts);
    ASSERT_EQ(r.exit_code, 0) << r.err;
    for (const std::string& name : files_of(dir / "c")) {
      if (name == "report.json") continue;
      EXPECT_TRUE(xsect::test::slurp(dir / "c" / name) == xsect::test::slurp(dir / "d" / name)) << name;
    }
  }
  fs::remove_all(dir);
}
