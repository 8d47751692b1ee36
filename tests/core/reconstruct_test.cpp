// xsect::core::reconstruct (public header xsect/core/reconstruct.h) and `xsect reconstruct`:
// full sections with disks, checked by hand-computed shapes, by eval::validate_interface_mesh
// and by a plain-double evaluation of DESIGN.md §2 on a grid.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "common/design_reference.h"
#include "common/run_cli.h"
#include "xsect/common/errors.h"
#include "xsect/core/reconstruct.h"
#include "xsect/eval/validate_output.h"
#include "xsect/meshing/label_stats.h"
#include "xsect/sections/io.h"
#include "xsect/sections/validate.h"

namespace xsect::core {
namespace {

using sections::Label;
using sections::Section;
using sections::SectionSet;

constexpr double kPi = 3.14159265358979323846;

Ring2 disk(double r, int n = 24) {
  Ring2 ring;
  for (int i = 0; i < n; ++i)
    ring.push_back({r * std::cos(2 * kPi * i / n), r * std::sin(2 * kPi * i / n)});
  return ring;
}

Section full_section(std::string id, Point3 o, Vector3 u, Vector3 v, double radius, Label l) {
  Section s;
  s.id = std::move(id);
  s.origin = o;
  s.u = u;
  s.v = v;
  s.regions.push_back({l, {disk(radius), {}}});
  return s;
}

SectionSet make_set(std::vector<Section> secs, Box3 box) {
  SectionSet s;
  s.labels = {{1, "one", {1, 0, 0}}, {2, "two", {0, 1, 0}}};
  s.box = box;
  s.sections = std::move(secs);
  sections::validate_sections(s, "test");
  return s;
}

double ring_area(const Ring2& r) { return std::abs(signed_area(r)); }
double ring_perimeter(const Ring2& r) {
  double p = 0;
  for (std::size_t i = 0; i < r.size(); ++i) {
    const Point2 a = r[i], b = r[(i + 1) % r.size()];
    p += std::hypot(b.x - a.x, b.y - a.y);
  }
  return p;
}

/// Every reconstruction must pass all checks of eval on its double output, and the rounding
/// must not have left a defect.
void expect_valid(const Reconstruction& r, const SectionSet& s) {
  const eval::ValidationResult v = eval::validate_interface_mesh(r.interfaces, &s);
  for (const auto& i : v.issues) ADD_FAILURE() << i.check << " " << i.where << ": " << i.message;
  for (const auto& d : r.stats.rounding_defects) ADD_FAILURE() << "rounding: " << d;
}

meshing::LabelStats stats(const Reconstruction& r, Label l) {
  return meshing::label_stats(meshing::extract_label_surface(r.interfaces, l));
}

bool has_vertex(const meshing::InterfaceMesh& m, const Point3& p, double tol = 1e-12) {
  for (const auto& v : m.vertices)
    if (norm(v - p) <= tol) return true;
  return false;
}

TEST(Reconstruct, OneFullPlaneWithADiskGivesACylinderCappedByTheBoxBisectors) {
  const SectionSet s =
      make_set({full_section("z0", {0, 0, 0}, {1, 0, 0}, {0, 1, 0}, 1.0, 1)}, {{-2, -2, -1}, {2, 2, 1}});
  const Reconstruction r = reconstruct(s);
  expect_valid(r, s);
  // Over the disk the plane's front wins for |z| < 1/2 (bisector with the z faces).
  const Ring2 d = disk(1.0);
  const auto st = stats(r, 1);
  EXPECT_NEAR(st.volume_mm3, ring_area(d), 1e-9);
  EXPECT_NEAR(st.area_mm2, 2 * ring_area(d) + ring_perimeter(d), 1e-9);
  EXPECT_EQ(st.components, 1u);
  EXPECT_TRUE(has_vertex(r.interfaces, {1, 0, 0.5}));
  EXPECT_TRUE(has_vertex(r.interfaces, {1, 0, -0.5}));
  for (const auto& p : r.interfaces.vertices) EXPECT_LE(std::abs(p.z), 0.5 + 1e-12);
  EXPECT_EQ(r.stats.sections, 1u);
  EXPECT_EQ(r.stats.input_vertices, 24u);
  EXPECT_EQ(r.stats.output_vertices, r.interfaces.vertices.size());
  EXPECT_EQ(r.stats.output_triangles, r.interfaces.triangles.size());
  EXPECT_GT(r.stats.overlays, 0u);
  EXPECT_TRUE(r.box.from_input);
}

TEST(Reconstruct, TwoParallelDisksGiveOneClosedSolidSteppedAtTheirBisector) {
  const SectionSet s = make_set({full_section("lo", {0, 0, -0.5}, {1, 0, 0}, {0, 1, 0}, 1.0, 1),
                                 full_section("hi", {0, 0, 0.5}, {1, 0, 0}, {0, 1, 0}, 0.7, 1)},
                                {{-2, -2, -1.5}, {2, 2, 1.5}});
  const Reconstruction r = reconstruct(s);
  expect_valid(r, s);
  const auto st = stats(r, 1);
  // Lower disk from z = -1 to 0, upper disk from 0 to 1.
  EXPECT_NEAR(st.volume_mm3, ring_area(disk(1.0)) + ring_area(disk(0.7)), 1e-9);
  EXPECT_EQ(st.components, 1u);
}

TEST(Reconstruct, ThreeOrthogonalDisksThroughASphereCentreMatchTheEarliestFrontOnAGrid) {
  const Box3 box{{-1.4, -1.4, -1.4}, {1.4, 1.4, 1.4}};
  const SectionSet s = make_set({full_section("xy", {0, 0, 0}, {1, 0, 0}, {0, 1, 0}, 1.0, 1),
                                 full_section("yz", {0, 0, 0}, {0, 1, 0}, {0, 0, 1}, 1.0, 1),
                                 full_section("zx", {0, 0, 0}, {0, 0, 1}, {1, 0, 0}, 1.0, 2)},
                                box);
  ReconstructOptions opt;
  opt.threads = 2;
  const Reconstruction r = reconstruct(s, opt);
  expect_valid(r, s);
  const auto s1 = meshing::extract_label_surface(r.interfaces, 1);
  const auto s2 = meshing::extract_label_surface(r.interfaces, 2);
  EXPECT_GT(meshing::label_stats(s1).volume_mm3, 0);
  EXPECT_GT(meshing::label_stats(s2).volume_mm3, 0);
  // Full sections: the extension speed does not matter (w = 1 here).
  const int n = 11;
  EXPECT_GT(xsect::test::compare_on_grid(r, s, 1.0, n, 1e-6), n * n * n * 9 / 10);
}

TEST(Reconstruct, ThreeOrthogonalDisksGiveAFullyValidDoubleMesh) {
  const Box3 box{{-1.4, -1.4, -1.4}, {1.4, 1.4, 1.4}};
  const SectionSet s = make_set({full_section("xy", {0, 0, 0}, {1, 0, 0}, {0, 1, 0}, 1.0, 1),
                                 full_section("yz", {0, 0, 0}, {0, 1, 0}, {0, 0, 1}, 1.0, 1),
                                 full_section("zx", {0, 0, 0}, {0, 0, 1}, {1, 0, 0}, 1.0, 2)},
                                box);
  expect_valid(reconstruct(s), s);
}

TEST(Reconstruct, CrossingSectionsThatDisagreeOnTheirCommonLineAreValidInput) {
  // Plane z = 0 says label 1 on the square |x|, |y| <= 1; plane y = 0 says label 2 on
  // |x| <= 0.6, |z| <= 0.5. On their common line (the x axis) they disagree for |x| <= 0.6
  // (1 against 2) and for 0.6 < |x| <= 1 (1 against 0). Valid input (issue 3): each plane
  // keeps its own image, and the 1|2 interface meets the line where plane y = 0's contour
  // crosses it, at x = +-0.6.
  Section xy;
  xy.id = "xy";
  xy.origin = {0, 0, 0}, xy.u = {1, 0, 0}, xy.v = {0, 1, 0};
  xy.regions.push_back({1, {{{-1, -1}, {1, -1}, {1, 1}, {-1, 1}}, {}}});
  Section zx;
  zx.id = "zx";
  zx.origin = {0, 0, 0}, zx.u = {0, 0, 1}, zx.v = {1, 0, 0};  // n = u x v = (0, 1, 0)
  zx.regions.push_back({2, {{{-0.5, -0.6}, {0.5, -0.6}, {0.5, 0.6}, {-0.5, 0.6}}, {}}});
  const SectionSet s = make_set({xy, zx}, {{-1.5, -1.5, -1.5}, {1.5, 1.5, 1.5}});
  const Reconstruction r = reconstruct(s);
  expect_valid(r, s);
  EXPECT_GT(stats(r, 1).volume_mm3, 0);
  EXPECT_GT(stats(r, 2).volume_mm3, 0);
  EXPECT_TRUE(has_vertex(r.interfaces, {0.6, 0, 0}));
  EXPECT_TRUE(has_vertex(r.interfaces, {-0.6, 0, 0}));
  const int n = 12;
  EXPECT_GT(xsect::test::compare_on_grid(r, s, 1.0, n, 1e-6), n * n * n * 9 / 10);
}

TEST(Reconstruct, RejectsANonPositiveExtensionSpeedNamingTheOption) {
  const SectionSet s =
      make_set({full_section("z0", {0, 0, 0}, {1, 0, 0}, {0, 1, 0}, 1.0, 1)}, {{-2, -2, -1}, {2, 2, 1}});
  ReconstructOptions opt;
  opt.extension_speed = 1.0;
  EXPECT_NO_THROW(reconstruct(s, opt));
  opt.extension_speed = 0;
  try {
    reconstruct(s, opt);
    FAIL() << "no InputError";
  } catch (const InputError& e) {
    EXPECT_EQ(e.field, "extension-speed");
  }
}

TEST(ReconstructCli, WritesMeshesSectionsAndReportIntoOutdir) {
  namespace fs = std::filesystem;
  const fs::path dir = test::fresh_dir("reconstruct_cli");
  SectionSet s = make_set({full_section("lo", {0, 0, -0.5}, {1, 0, 0}, {0, 1, 0}, 1.0, 1),
                           full_section("hi", {0, 0, 0.5}, {1, 0, 0}, {0, 1, 0}, 0.7, 2)},
                          {{-2, -2, -1.5}, {2, 2, 1.5}});
  s.box.reset();  // the CLI derives it
  sections::write_sections_json(s, (dir / "in.json").string());
  const fs::path out = dir / "out";
  const test::CliResult ok = test::run_cli("reconstruct '" + (dir / "in.json").string() + "' -o '" +
                                           out.string() + "' --format stl,vtp --threads 2 --quiet");
  ASSERT_EQ(ok.exit_code, 0) << ok.err;
  EXPECT_EQ(ok.err, "");
  for (const char* f : {"interfaces.vtp", "label_1.stl", "label_2.stl", "label_1.vtp",
                        "sections.json", "report.json"})
    EXPECT_TRUE(fs::exists(out / f)) << f;
  const auto rep = nlohmann::json::parse(test::slurp(out / "report.json"));
  EXPECT_EQ(rep["table1"]["sections"], 2);
  EXPECT_EQ(rep["table1"]["input_vertices"], 48);
  EXPECT_GT(rep["table1"]["arrangement_cells"].get<int>(), 0);
  EXPECT_GT(rep["table1"]["output_triangles"].get<int>(), 0);
  EXPECT_EQ(rep["labels"].size(), 2u);
  EXPECT_GT(rep["labels"][0]["volume_mm3"].get<double>(), 0);
  EXPECT_GT(rep["peak_memory_mb"].get<double>(), 0);
  EXPECT_TRUE(rep["stages_s"].contains("diagram"));
  EXPECT_FALSE(rep["box"]["from_input"].get<bool>());
  const SectionSet used = sections::read_sections_json((out / "sections.json").string());
  ASSERT_TRUE(used.box.has_value());
  EXPECT_EQ(used.box->min.x, rep["box"]["min"][0].get<double>());
  for (const auto& i : eval::validate_output_dir(out.string(), (out / "sections.json").string()).issues)
    ADD_FAILURE() << i.check << " " << i.where << ": " << i.message;
  EXPECT_TRUE(rep["rounding"]["defects"].empty());

  // Bad usage: a missing input is a usage error (2); a bad margin too.
  EXPECT_EQ(test::run_cli("reconstruct '" + (dir / "missing.json").string() + "' -o '" +
                          out.string() + "'").exit_code, 2);
  EXPECT_EQ(test::run_cli("reconstruct '" + (dir / "in.json").string() + "' -o '" + out.string() +
                          "' --margin -1").exit_code, 2);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace xsect::core
