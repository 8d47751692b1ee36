// tests for `xsect render` (modules/render): pictures are made headless and show the labels.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <vtkImageData.h>
#include <vtkNew.h>
#include <vtkPNGReader.h>

#include <filesystem>

#include "common/run_cli.h"
#include "xsect/io/mesh_io.h"
#include "xsect/sections/io.h"

namespace fs = std::filesystem;
using namespace xsect;

namespace {

// Closed axis-aligned box surface with outward normals, as label `l` against label 0.
void add_box(meshing::InterfaceMesh& m, Point3 lo, Point3 hi, sections::Label l) {
  const auto base = static_cast<std::int32_t>(m.vertices.size());
  for (int i = 0; i < 8; ++i)
    m.vertices.push_back({i & 1 ? hi.x : lo.x, i & 2 ? hi.y : lo.y, i & 4 ? hi.z : lo.z});
  const int q[6][4] = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4}, {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
  for (const auto& f : q) {
    for (const auto& t : {std::array<int, 3>{f[0], f[1], f[2]}, std::array<int, 3>{f[0], f[2], f[3]}}) {
      m.triangles.push_back({base + t[0], base + t[1], base + t[2]});
      m.label_back.push_back(l);   // normal points out of l, into 0
      m.label_front.push_back(0);
    }
  }
}

struct Rgb { int r, g, b; };

Rgb pixel(vtkImageData* img, int x, int y) {
  auto* p = static_cast<unsigned char*>(img->GetScalarPointer(x, y, 0));
  return {p[0], p[1], p[2]};
}

/// Reddish / bluish pixels in the left and right halves of a PNG, and its size.
struct Counts { int red_left = 0, red_right = 0, blue_left = 0, blue_right = 0, width = 0, height = 0; };

Counts count_colours(const fs::path& png) {
  vtkNew<vtkPNGReader> reader;
  reader->SetFileName(png.string().c_str());
  reader->Update();
  vtkImageData* img = reader->GetOutput();
  int dims[3];
  img->GetDimensions(dims);
  Counts n;
  n.width = dims[0];
  n.height = dims[1];
  for (int y = 0; y < dims[1]; ++y)
    for (int x = 0; x < dims[0]; ++x) {
      const Rgb c = pixel(img, x, y);
      const bool red = c.r > 2 * c.b + 20 && c.r > 2 * c.g + 20;
      const bool blue = c.b > 2 * c.r + 20 && c.b > c.g + 20;
      (x < dims[0] / 2 ? n.red_left : n.red_right) += red;
      (x < dims[0] / 2 ? n.blue_left : n.blue_right) += blue;
    }
  return n;
}

}  // namespace

TEST(RenderCli, DrawsEachLabelInItsColourHeadless) {
  const fs::path dir = test::fresh_dir("render_two_boxes");
  meshing::InterfaceMesh m;
  add_box(m, {0, 0, 0}, {10, 10, 10}, 1);
  add_box(m, {20, 0, 0}, {30, 10, 10}, 2);
  sections::SectionSet s;
  s.labels = {{1, "red", {0.9, 0.1, 0.1}}, {2, "blue", {0.1, 0.2, 0.9}}};
  sections::Section sec;
  sec.id = "s0";
  sec.origin = {0, 0, 5};
  sec.regions.push_back({1, {{{0, 0}, {10, 0}, {10, 10}, {0, 10}}, {}}});
  s.sections.push_back(sec);
  io::write_output_meshes(m, dir.string(), {io::MeshFormat::stl}, s.labels);
  sections::write_sections_json(s, (dir / "sections.json").string());

  const fs::path png = dir / "picture.png";
  auto r = test::run_cli("render '" + dir.string() + "' -o '" + png.string() +
                         "' --view coronal --width 400 --height 300 --no-legend --sections");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  ASSERT_TRUE(fs::exists(png));
  const Counts n = count_colours(png);
  ASSERT_EQ(n.width, 400);
  ASSERT_EQ(n.height, 300);
  // Coronal view in LPS: patient left (+x) on the picture's right. Box 1 (x 0..10) is on the
  // left half, box 2 (x 20..30) on the right half; count reddish / bluish pixels per half.
  EXPECT_GT(n.red_left, 2000);
  EXPECT_GT(n.blue_right, 2000);
  EXPECT_LT(n.red_right, n.red_left / 20);
  EXPECT_LT(n.blue_left, n.blue_right / 20);
}

TEST(RenderCli, RejectsAFolderWithoutSurfaces) {
  const fs::path dir = test::fresh_dir("render_empty");
  auto r = test::run_cli("render '" + dir.string() + "' -o '" + (dir / "p.png").string() + "'");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("no label_"), std::string::npos) << r.err;
}

// The render module is a shared library that `xsect render` loads at run time (render.h):
// other commands must not load VTK's rendering stack (~60 ms CPU of start-up each).
TEST(RenderCli, OnlyTheRenderCommandLoadsTheRenderModule) {
  const fs::path dir = test::fresh_dir("render_lazy");
  auto libs_loaded_by = [&](const std::string& args) {
    const fs::path log = dir / "ld.txt";
    const std::string cmd = "LD_DEBUG=files '" + std::string(XSECT_CLI) + "' " + args + " >/dev/null 2>'" + log.string() + "'";
    (void)std::system(cmd.c_str());
    return test::slurp(log);
  };
  const std::string version = libs_loaded_by("--version");
  ASSERT_NE(version.find("libvtkCommonCore"), std::string::npos) << "LD_DEBUG gave no library list";
  EXPECT_EQ(version.find("libvtkRenderingCore"), std::string::npos);
  EXPECT_EQ(version.find("libxsect_render"), std::string::npos);
  meshing::InterfaceMesh m;
  add_box(m, {0, 0, 0}, {10, 10, 10}, 1);
  io::write_output_meshes(m, dir.string(), {io::MeshFormat::stl}, {{1, "red", {0.9, 0.1, 0.1}}});
  const std::string render = libs_loaded_by("render '" + dir.string() + "' -o '" + (dir / "p.png").string() +
                                            "' --width 96 --height 64");
  EXPECT_TRUE(fs::exists(dir / "p.png"));
  EXPECT_NE(render.find("libxsect_render"), std::string::npos);
  EXPECT_NE(render.find("libvtkRenderingCore"), std::string::npos);
}

TEST(RenderCli, NamesTheRenderModuleWhenItIsMissing) {
  // The executable alone, without libxsect_render.so beside it: a clear error, no crash.
  const fs::path dir = test::fresh_dir("render_no_module");
  fs::copy_file(XSECT_CLI, dir / "xsect");
  meshing::InterfaceMesh m;
  add_box(m, {0, 0, 0}, {10, 10, 10}, 1);
  io::write_output_meshes(m, dir.string(), {io::MeshFormat::stl}, {{1, "red", {0.9, 0.1, 0.1}}});
  const std::string cmd = "DISPLAY=:0 '" + (dir / "xsect").string() + "' render '" + dir.string() + "' -o '" +
                          (dir / "p.png").string() + "' >/dev/null 2>'" + (dir / "err.txt").string() + "'";
  const int st = std::system(cmd.c_str());
  EXPECT_EQ(WEXITSTATUS(st), 1);
  const std::string err = test::slurp(dir / "err.txt");
  EXPECT_NE(err.find("libxsect_render.so"), std::string::npos) << err;
  EXPECT_NE(err.find("cannot load the render module"), std::string::npos) << err;
  EXPECT_FALSE(fs::exists(dir / "p.png"));
}

TEST(RenderCli, RejectsAnUnknownView) {
  const fs::path dir = test::fresh_dir("render_view");
  auto r = test::run_cli("render '" + dir.string() + "' -o p.png --view top");
  EXPECT_EQ(r.exit_code, 2);
}

namespace {

// Two unit-less cubes as "label cells" (cell 0 label 1 at x 0..10, cell 1 label 2 at x 20..30),
// outward counter-clockwise faces, as written by `xsect reconstruct --dump-stages`.
meshing::PolygonSoup two_cube_cells() {
  meshing::PolygonSoup s;
  s.cell_arrays.reserve(2);
  auto& cell = s.add_cell_array("cell");
  auto& label = s.add_cell_array("label");
  const int q[6][4] = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4}, {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
  for (int c = 0; c < 2; ++c) {
    const auto base = static_cast<std::int32_t>(s.vertices.size());
    const double x0 = 20.0 * c;
    for (int i = 0; i < 8; ++i)
      s.vertices.push_back({x0 + (i & 1 ? 10 : 0), i & 2 ? 10.0 : 0.0, i & 4 ? 10.0 : 0.0});
    for (const auto& f : q) {
      s.polygons.push_back({base + f[0], base + f[1], base + f[2], base + f[3]});
      cell.push_back(c);
      label.push_back(c + 1);
    }
  }
  return s;
}

}  // namespace

TEST(RenderCli, DrawsAStageFileByLabelAndClipsCellsAway) {
  const fs::path dir = test::fresh_dir("render_stage");
  fs::create_directories(dir / "stages");
  io::write_polygon_soup_vtp(two_cube_cells(), (dir / "stages" / "stage_label_cells.vtp").string());
  sections::SectionSet s;
  s.labels = {{1, "red", {0.9, 0.1, 0.1}}, {2, "blue", {0.1, 0.2, 0.9}}};
  sections::Section sec;
  sec.id = "s0";
  sec.origin = {0, 0, 5};
  s.sections.push_back(sec);
  sections::write_sections_json(s, (dir / "sections.json").string());  // colours, found one up

  const std::string stage = "'" + (dir / "stages" / "stage_label_cells.vtp").string() + "'";
  const fs::path png = dir / "stage.png";
  auto r = test::run_cli("render " + stage + " -o '" + png.string() +
                         "' --view coronal --width 400 --height 300 --no-legend");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  Counts n = count_colours(png);
  EXPECT_GT(n.red_left, 2000);
  EXPECT_GT(n.blue_right, 2000);
  EXPECT_LT(n.red_right, n.red_left / 20);
  EXPECT_LT(n.blue_left, n.blue_right / 20);

  // Keep only cells whose centroid has x < 15: the blue cube disappears.
  r = test::run_cli("render " + stage + " -o '" + png.string() +
                    "' --view coronal --width 400 --height 300 --no-legend --clip 'x<15'");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  n = count_colours(png);
  EXPECT_GT(n.red_left + n.red_right, 2000);
  EXPECT_EQ(n.blue_left + n.blue_right, 0);

  r = test::run_cli("render " + stage + " -o '" + png.string() + "' --color-by owner");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("owner"), std::string::npos) << r.err;
  r = test::run_cli("render " + stage + " -o '" + png.string() + "' --clip 'w<1'");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("--clip"), std::string::npos) << r.err;
  r = test::run_cli("render " + stage + " -o '" + png.string() + "' --clip 'x>100'");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("leave no cell to draw"), std::string::npos) << r.err;
}
