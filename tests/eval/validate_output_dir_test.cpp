// tests for validate_output_dir (xsect/eval/validate_output.h) and `xsect validate`.
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sys/wait.h>
#include <unistd.h>

#include "io/test_meshes.h"
#include "xsect/common/errors.h"
#include "xsect/eval/validate_output.h"
#include "xsect/io/mesh_io.h"
#include "xsect/sections/io.h"

namespace fs = std::filesystem;
using namespace xsect;

namespace {

fs::path fresh_dir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() /
                     ("xsect_validate_test_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

bool has_check(const eval::ValidationResult& r, const std::string& check) {
  for (const auto& i : r.issues)
    if (i.check == check) return true;
  return false;
}

struct CliRun {
  int code = -1;
  std::string out;
};

CliRun run_cli(const std::string& args) {
  CliRun r;
  FILE* p = ::popen((std::string(XSECT_CLI) + " " + args + " 2>&1").c_str(), "r");
  if (!p) return r;
  char buf[512];
  while (std::fgets(buf, sizeof buf, p)) r.out += buf;
  const int st = ::pclose(p);
  r.code = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
  return r;
}

const std::vector<sections::LabelInfo> kLabels = {{1, "a", {1, 0, 0}}, {2, "b", {0, 0, 1}}};

}  // namespace

TEST(ValidateOutputDir, AcceptsAFolderWrittenByWriteOutputMeshesInEveryFormat) {
  const fs::path d = fresh_dir("good");
  io::write_output_meshes(testmesh::two_cubes_sharing_a_face(), d.string(),
                          {io::MeshFormat::stl, io::MeshFormat::ply, io::MeshFormat::obj,
                           io::MeshFormat::vtp},
                          kLabels);
  const eval::ValidationResult r = eval::validate_output_dir(d.string());
  EXPECT_TRUE(r.ok()) << r.issues.front().check << ": " << r.issues.front().message;
}

TEST(ValidateOutputDir, RejectsALabelFileThatDisagreesWithTheInterfaceMeshOrIsMissing) {
  const fs::path d = fresh_dir("files");
  const meshing::InterfaceMesh m = testmesh::two_cubes_sharing_a_face();
  io::write_output_meshes(m, d.string(), {io::MeshFormat::ply}, kLabels);
  ASSERT_TRUE(eval::validate_output_dir(d.string()).ok());
  meshing::LabelSurface s = meshing::extract_label_surface(m, 2);
  s.triangles.pop_back();
  io::write_label_surface(s, io::MeshFormat::ply, (d / "label_2.ply").string());
  const eval::ValidationResult r = eval::validate_output_dir(d.string());
  EXPECT_TRUE(has_check(r, "files"));
  EXPECT_TRUE(has_check(r, "closed"));
  fs::remove(d / "label_2.ply");
  const eval::ValidationResult missing = eval::validate_output_dir(d.string());
  ASSERT_EQ(missing.issues.size(), 1u);
  EXPECT_EQ(missing.issues[0].check, "files");
  EXPECT_EQ(missing.issues[0].where, "label 2");
}

TEST(ValidateOutputDir, RejectsAFolderWithoutInterfacesVtpAsInputError) {
  const fs::path d = fresh_dir("empty");
  EXPECT_THROW(eval::validate_output_dir(d.string()), InputError);
}

TEST(ValidateCli, ExitsZeroOnAValidFolderWithSectionsAndOneOnABrokenOneNamingTheDefect) {
  const fs::path d = fresh_dir("cli");
  io::write_output_meshes(testmesh::two_cubes_sharing_a_face(), (d / "good").string(),
                          {io::MeshFormat::stl}, kLabels);
  // The bottom face z = 0 as a section: two squares sharing the 1|2 interface edge.
  sections::SectionSet s;
  s.labels = kLabels;
  sections::Section q;
  q.id = "bottom";
  q.regions = {{1, {{{0, 0}, {1, 0}, {1, 1}, {0, 1}}, {}}}, {2, {{{1, 0}, {2, 0}, {2, 1}, {1, 1}}, {}}}};
  s.sections.push_back(q);
  sections::write_sections_json(s, (d / "sections.json").string());
  const CliRun ok = run_cli("validate " + (d / "good").string() + " --sections " + (d / "sections.json").string());
  EXPECT_EQ(ok.code, 0) << ok.out;
  EXPECT_NE(ok.out.find("valid: 2 labels, 22 triangles"), std::string::npos) << ok.out;

  testmesh::Builder b;  // two interpenetrating labels
  b.box({0, 0, 0}, {2, 2, 2}, 1, 0);
  b.box({1, 1, 1}, {3, 3, 3}, 2, 0);
  io::write_output_meshes(b.m, (d / "bad").string(), {io::MeshFormat::stl}, kLabels);
  const CliRun bad = run_cli("validate " + (d / "bad").string());
  EXPECT_EQ(bad.code, 1) << bad.out;
  EXPECT_NE(bad.out.find("overlap: "), std::string::npos) << bad.out;
  EXPECT_NE(bad.out.find("INVALID: "), std::string::npos) << bad.out;

  const CliRun none = run_cli("validate " + (d / "nowhere").string());
  EXPECT_EQ(none.code, 2) << none.out;  // CLI11 ExistingDirectory check: usage error
}
