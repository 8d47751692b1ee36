// Frames manifests and label volumes -> sections: world positions, and bad inputs that
// must name the file and the frame. Images are written by the test through ITK
// (ingest::write_label_volume), so the real readers are exercised.
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>

#include "common/run_cli.h"
#include "xsect/common/errors.h"
#include "xsect/ingest/ingest.h"
#include "xsect/ingest/label_image_io.h"
#include "xsect/sections/io.h"

using namespace xsect;
using namespace xsect::ingest;
namespace fs = std::filesystem;

namespace {

LabelVolume image2d(int w, int h, std::int32_t fill = 0) {
  LabelVolume v;
  v.size = {w, h, 1};
  v.values.assign(std::size_t(w) * h, fill);
  v.file_dimension = 2;
  return v;
}
void set(LabelVolume& v, int i, int j, std::int32_t x, int k = 0) {
  v.values[std::size_t(i) + std::size_t(v.size[0]) * (std::size_t(j) + std::size_t(v.size[1]) * k)] = x;
}
void write_text(const fs::path& p, const std::string& s) { std::ofstream(p) << s; }

/// A rotation (about an oblique axis) times per-axis spacing, plus a translation.
struct Pose {
  double R[3][3];
  double t[3] = {12.5, -40.0, 7.25};
  double sx = 0.5, sy = 0.75;
  Pose() {
    const double ax[3] = {1 / std::sqrt(3.0), 1 / std::sqrt(3.0), 1 / std::sqrt(3.0)};
    const double a = 0.7, c = std::cos(a), s = std::sin(a), C = 1 - c;
    const double x = ax[0], y = ax[1], z = ax[2];
    const double m[3][3] = {{c + x * x * C, x * y * C - z * s, x * z * C + y * s},
                            {y * x * C + z * s, c + y * y * C, y * z * C - x * s},
                            {z * x * C - y * s, z * y * C + x * s, c + z * z * C}};
    for (int r = 0; r < 3; ++r)
      for (int k = 0; k < 3; ++k) R[r][k] = m[r][k];
  }
  Point3 world(double col, double row) const {
    return {t[0] + R[0][0] * sx * col + R[0][1] * sy * row, t[1] + R[1][0] * sx * col + R[1][1] * sy * row,
            t[2] + R[2][0] * sx * col + R[2][1] * sy * row};
  }
  std::string json() const {
    char b[600];
    std::snprintf(b, sizeof b, "[[%.17g,%.17g,%.17g,%.17g],[%.17g,%.17g,%.17g,%.17g],[%.17g,%.17g,%.17g,%.17g],[0,0,0,1]]",
                  R[0][0] * sx, R[0][1] * sy, R[0][2], t[0], R[1][0] * sx, R[1][1] * sy, R[1][2], t[1],
                  R[2][0] * sx, R[2][1] * sy, R[2][2], t[2]);
    return b;
  }
};

double dist(const Point3& a, const Point3& b) { return norm(a - b); }

bool has_world_vertex(const sections::Section& s, const Ring2& r, const Point3& p, double tol = 1e-9) {
  for (const Point2& q : r)
    if (dist(s.to_world(q), p) < tol) return true;
  return false;
}

/// Runs f, expects an InputError whose message contains every one of `needles`.
template <class F>
void expect_input_error(F f, std::vector<std::string> needles) {
  try {
    f();
    ADD_FAILURE() << "no InputError";
  } catch (const InputError& e) {
    for (const auto& n : needles) EXPECT_NE(std::string(e.what()).find(n), std::string::npos) << e.what();
  }
}

struct FramesFixture : ::testing::Test {
  fs::path dir;
  Pose pose;
  void SetUp() override {
    dir = test::fresh_dir(::testing::UnitTest::GetInstance()->current_test_info()->name());
    LabelVolume a = image2d(8, 6);
    for (int j = 1; j <= 3; ++j)
      for (int i = 2; i <= 5; ++i) set(a, i, j, 1);
    set(a, 6, 4, 2), set(a, 6, 5, 2), set(a, 7, 4, 2), set(a, 7, 5, 2);
    write_label_volume(a, (dir / "f0.png").string());
    LabelVolume m = image2d(8, 6, 1);
    for (int j = 0; j < 6; ++j) set(m, 0, j, 0);  // first column unknown
    write_label_volume(m, (dir / "f0_mask.png").string());
    LabelVolume b = image2d(8, 6, 1);
    write_label_volume(b, (dir / "f1.png").string());
  }
  std::string manifest(const std::string& frames, const std::string& extra = "") {
    return std::string("{\"format\": \"xsect-frames\", \"version\": 1,\n") +
           " \"labels\": [{\"id\": 1, \"name\": \"vessel\", \"color\": [0.8, 0.1, 0.1]},"
           " {\"id\": 2, \"name\": \"nerve\"}],\n" + extra + " \"frames\": [" + frames + "]}";
  }
  std::string frame(const std::string& id, const std::string& image, const std::string& more = "") {
    return "{\"id\": \"" + id + "\", \"image\": \"" + image + "\"" + more +
           ", \"image_to_world\": " + pose.json() + "}";
  }
  fs::path write_manifest(const std::string& text, const std::string& name = "m.frames.json") {
    write_text(dir / name, text);
    return dir / name;
  }
};

}  // namespace

TEST_F(FramesFixture, SectionVerticesLandAtTheWorldPositionsOfThePixelCorners) {
  const auto p = write_manifest(manifest(frame("f000", "f0.png", ", \"mask\": \"f0_mask.png\"") + "," +
                                         frame("f001", "f1.png")));
  sections::ReadNotes notes;
  const auto set = sections_from_frames(p.string(), {}, &notes);
  ASSERT_EQ(set.sections.size(), 2u);
  ASSERT_EQ(set.labels.size(), 2u);
  EXPECT_EQ(set.labels[0].name, "vessel");
  const auto& s = set.sections[0];
  EXPECT_EQ(s.id, "f000");
  EXPECT_LT(dist(s.origin, pose.world(0, 0)), 1e-12) << "origin = world position of pixel (0, 0)";
  EXPECT_LT(dist(s.origin + pose.sx * s.u, pose.world(1, 0)), 1e-12);
  EXPECT_LT(dist(s.origin + pose.sy * s.v, pose.world(0, 1)), 1e-12);
  ASSERT_EQ(s.regions.size(), 2u);
  const auto& r1 = s.regions[0];
  EXPECT_EQ(r1.label, 1);
  // Label-1 block: pixels 2..5 x 1..3 -> corners (1.5, 0.5) and (5.5, 3.5) in pixel units.
  EXPECT_TRUE(has_world_vertex(s, r1.shape.outer, pose.world(1.5, 0.5)));
  EXPECT_TRUE(has_world_vertex(s, r1.shape.outer, pose.world(5.5, 0.5)));
  // Its corner (5.5, 3.5) touches the label-2 block diagonally: background connects there
  // (diagonal rule), so neither region has that point as a vertex.
  EXPECT_FALSE(has_world_vertex(s, r1.shape.outer, pose.world(5.5, 3.5)));
  // Known region: the mask drops column 0, so it starts at pixel corner 0.5.
  ASSERT_TRUE(s.known);
  ASSERT_EQ(s.known->size(), 1u);
  EXPECT_TRUE(has_world_vertex(s, (*s.known)[0].outer, pose.world(0.5, -0.5)));
  EXPECT_FALSE(has_world_vertex(s, (*s.known)[0].outer, pose.world(-0.5, -0.5)));
  // The label-2 block touches the image corner: it shares vertices with the known region.
  EXPECT_TRUE(has_world_vertex(s, s.regions[1].shape.outer, pose.world(7.5, 5.5)));
  EXPECT_TRUE(has_world_vertex(s, (*s.known)[0].outer, pose.world(7.5, 5.5)));
  // Frame 2: all label 1, whole image known.
  ASSERT_EQ(set.sections[1].regions.size(), 1u);
  EXPECT_TRUE(has_world_vertex(set.sections[1], set.sections[1].regions[0].shape.outer, pose.world(-0.5, -0.5)));
}

TEST_F(FramesFixture, FrameWithoutKnownPixelsIsSkippedWithANoteAndAllSkippedIsAnError) {
  write_label_volume(image2d(8, 6, 0), (dir / "empty_mask.png").string());
  const auto p = write_manifest(manifest(frame("a", "f1.png") + "," +
                                         frame("b", "f1.png", ", \"mask\": \"empty_mask.png\"")));
  sections::ReadNotes notes;
  const auto set = sections_from_frames(p.string(), {}, &notes);
  ASSERT_EQ(set.sections.size(), 1u);
  EXPECT_EQ(set.sections[0].id, "a");
  ASSERT_EQ(notes.messages.size(), 1u);
  EXPECT_NE(notes.messages[0].find("section 'b': no known pixel; skipped"), std::string::npos) << notes.messages[0];
  const auto q = write_manifest(manifest(frame("b", "f1.png", ", \"mask\": \"empty_mask.png\"")));
  expect_input_error([&] { sections_from_frames(q.string()); }, {"m.frames.json", "no frame"});
}

TEST_F(FramesFixture, HeaderGeometryIsUsedWhenThePoseIsOmitted) {
  LabelVolume v = image2d(5, 4, 0);
  set(v, 2, 2, 1), set(v, 3, 2, 1), set(v, 2, 1, 1), set(v, 3, 1, 1);
  v.file_dimension = 3;
  v.origin = {1, 2, 3};
  v.spacing = {0.5, 2.0, 1.0};
  v.direction = {{{0, -1, 0}, {1, 0, 0}, {0, 0, 1}}};
  write_label_volume(v, (dir / "h.nrrd").string());
  const auto p = write_manifest(manifest("{\"id\": \"h\", \"image\": \"h.nrrd\"}"));
  const auto set = sections_from_frames(p.string());
  ASSERT_EQ(set.sections.size(), 1u);
  const auto& s = set.sections[0];
  EXPECT_EQ(s.origin, (Point3{1, 2, 3}));
  EXPECT_EQ(s.u, (Vector3{0, 1, 0}));
  EXPECT_EQ(s.v, (Vector3{-1, 0, 0}));
  ASSERT_EQ(s.regions.size(), 1u);
  // Corner (1.5, 0.5) px -> origin + 0.75*u + 1.0*v.
  EXPECT_TRUE(has_world_vertex(s, s.regions[0].shape.outer, {1 - 1.0, 2 + 0.75, 3}));
}

TEST_F(FramesFixture, TinyNonOrthogonalityIsRepairedAndNotedLargerIsRefused) {
  Pose bent = pose;
  bent.R[0][1] += 2e-5;  // cos ~ 2e-5 < 1e-4
  std::string f = "{\"id\": \"a\", \"image\": \"f1.png\", \"image_to_world\": " + bent.json() + "}";
  sections::ReadNotes notes;
  const auto set = sections_from_frames(write_manifest(manifest(f)).string(), {}, &notes);
  ASSERT_EQ(set.sections.size(), 1u);
  EXPECT_NEAR(dot(set.sections[0].u, set.sections[0].v), 0.0, 1e-15);
  ASSERT_FALSE(notes.messages.empty());
  EXPECT_NE(notes.messages[0].find("made orthogonal"), std::string::npos) << notes.messages[0];
  bent.R[0][1] += 0.05;
  f = "{\"id\": \"a\", \"image\": \"f1.png\", \"image_to_world\": " + bent.json() + "}";
  const auto p = write_manifest(manifest(f));
  expect_input_error([&] { sections_from_frames(p.string()); },
                     {"m.frames.json", "section 'a'", "image_to_world", "not orthogonal"});
}

TEST_F(FramesFixture, BadInputsGiveAnInputErrorNamingTheFileAndTheFrame) {
  const std::string M = "m.frames.json";
  // Missing image.
  auto p = write_manifest(manifest(frame("f7", "nope.png")));
  expect_input_error([&] { sections_from_frames(p.string()); }, {M, "section 'f7'", "nope.png", "not found"});
  // Unreadable image.
  write_text(dir / "junk.png", "this is not a png");
  p = write_manifest(manifest(frame("f7", "junk.png")));
  expect_input_error([&] { sections_from_frames(p.string()); }, {M, "section 'f7'", "junk.png"});
  // Mask size mismatch.
  write_label_volume(image2d(3, 3, 1), (dir / "small_mask.png").string());
  p = write_manifest(manifest(frame("f7", "f0.png", ", \"mask\": \"small_mask.png\"")));
  expect_input_error([&] { sections_from_frames(p.string()); }, {M, "section 'f7'", "mask", "3x3"});
  // Label not in the table.
  LabelVolume l = image2d(4, 4, 0);
  set(l, 1, 1, 9);
  write_label_volume(l, (dir / "nine.png").string());
  p = write_manifest(manifest(frame("f7", "nine.png")));
  expect_input_error([&] { sections_from_frames(p.string()); }, {M, "section 'f7'", "label 9", "not in the label table"});
  // ... but with unknown_value 9 it is simply unknown.
  p = write_manifest(manifest(frame("f7", "nine.png"), "\"unknown_value\": 9,\n"));
  EXPECT_NO_THROW(sections_from_frames(p.string()));
  // 3D image as a frame.
  LabelVolume v;
  v.size = {3, 3, 2};
  v.values.assign(18, 1);
  write_label_volume(v, (dir / "vol.nrrd").string());
  p = write_manifest(manifest(frame("f7", "vol.nrrd")));
  expect_input_error([&] { sections_from_frames(p.string()); }, {M, "section 'f7'", "3D image"});
  // Bad poses.
  auto with_pose = [&](const std::string& m) {
    return write_manifest(manifest("{\"id\": \"f7\", \"image\": \"f1.png\", \"image_to_world\": " + m + "}"));
  };
  p = with_pose("[[1,0,0,0],[0,1,0,0],[0,0,1,0],[0,0,1,1]]");
  expect_input_error([&] { sections_from_frames(p.string()); }, {M, "section 'f7'", "last row"});
  p = with_pose("[[0,0,0,0],[0,1,0,0],[0,0,1,0],[0,0,0,1]]");
  expect_input_error([&] { sections_from_frames(p.string()); }, {M, "section 'f7'", "singular"});
  p = with_pose("[[1,2,0,0],[0,0,0,0],[0,0,1,0],[0,0,0,1]]");
  expect_input_error([&] { sections_from_frames(p.string()); }, {M, "section 'f7'", "parallel"});
  p = with_pose("[[1,0,0],[0,1,0,0],[0,0,1,0],[0,0,0,1]]");
  expect_input_error([&] { sections_from_frames(p.string()); }, {M, "section 'f7'", "4x4"});
  p = with_pose("[[1,0,0,0],[0,1,0,1e999],[0,0,1,0],[0,0,0,1]]");
  expect_input_error([&] { sections_from_frames(p.string()); }, {M});
  // PNG without pose.
  p = write_manifest(manifest("{\"id\": \"f7\", \"image\": \"f1.png\"}"));
  expect_input_error([&] { sections_from_frames(p.string()); }, {M, "section 'f7'", "image_to_world", "no geometry"});
  // Not a manifest, duplicate ids.
  p = write_manifest("{\"format\": \"other\", \"version\": 1, \"frames\": []}");
  expect_input_error([&] { sections_from_frames(p.string()); }, {M, "format"});
  p = write_manifest(manifest(frame("x", "f1.png") + "," + frame("x", "f1.png")));
  expect_input_error([&] { sections_from_frames(p.string()); }, {M, "section 'x'", "twice"});
}

TEST(LabelVolume, ObliqueNrrdSlicesLandWhereTheVoxelCentresAre) {
  const fs::path dir = test::fresh_dir("oblique_nrrd");
  LabelVolume v;
  v.size = {7, 6, 5};
  v.values.assign(7 * 6 * 5, 0);
  for (int k = 1; k <= 3; ++k)
    for (int j = 2; j <= 4; ++j)
      for (int i = 1; i <= 4; ++i) set(v, i, j, k == 2 && i == 4 ? 3 : 2, k);
  v.origin = {-10.5, 3.25, 100.0};
  v.spacing = {0.7, 1.1, 2.3};
  const Pose rot;  // an oblique rotation
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) v.direction[r][c] = rot.R[r][c];
  const std::string path = (dir / "oblique.nrrd").string();
  write_label_volume(v, path);
  auto world = [&](double i, double j, double k) {  // ITK: origin + D * diag(spacing) * index
    const double s[3] = {v.spacing[0] * i, v.spacing[1] * j, v.spacing[2] * k};
    return Point3{v.origin.x + rot.R[0][0] * s[0] + rot.R[0][1] * s[1] + rot.R[0][2] * s[2],
                  v.origin.y + rot.R[1][0] * s[0] + rot.R[1][1] * s[1] + rot.R[1][2] * s[2],
                  v.origin.z + rot.R[2][0] * s[0] + rot.R[2][1] * s[1] + rot.R[2][2] * s[2]};
  };
  IngestOptions o;
  o.trace.min_island_px = 0;
  const auto set = sections_from_label_volume(path, o);
  ASSERT_EQ(set.sections.size(), 3u) << "auto: the slices holding labels";
  EXPECT_EQ(set.sections[0].id, "k001");
  const auto& s = set.sections[1];  // k = 2
  EXPECT_LT(dist(s.origin, world(0, 0, 2)), 1e-12);
  ASSERT_EQ(s.regions.size(), 2u);
  EXPECT_EQ(s.regions[0].label, 2);
  EXPECT_EQ(s.regions[1].label, 3);
  EXPECT_TRUE(has_world_vertex(s, s.regions[0].shape.outer, world(0.5, 1.5, 2)));
  EXPECT_TRUE(has_world_vertex(s, s.regions[1].shape.outer, world(4.5, 4.5, 2)));
  EXPECT_TRUE(has_world_vertex(s, s.regions[0].shape.outer, world(3.5, 4.5, 2)));
  EXPECT_TRUE(has_world_vertex(s, s.regions[1].shape.outer, world(3.5, 4.5, 2)));
  // Axis i, explicit slices: plane (j, k) at i = 3.
  o.axis = 'i';
  o.slices = {3};
  const auto si = sections_from_label_volume(path, o);
  ASSERT_EQ(si.sections.size(), 1u);
  EXPECT_EQ(si.sections[0].id, "i003");
  EXPECT_LT(dist(si.sections[0].origin, world(3, 0, 0)), 1e-12);
  ASSERT_EQ(si.sections[0].regions.size(), 1u);
  EXPECT_TRUE(has_world_vertex(si.sections[0], si.sections[0].regions[0].shape.outer, world(3, 1.5, 0.5)));
  // Out-of-range slice and a 2D image are refused, naming the file.
  o.slices = {7};
  expect_input_error([&] { sections_from_label_volume(path, o); }, {"oblique.nrrd", "slice 7"});
  write_label_volume(image2d(3, 3, 1), (dir / "flat.png").string());
  expect_input_error([&] { sections_from_label_volume((dir / "flat.png").string(), {}); }, {"flat.png", "2D"});
}

TEST(LabelVolume, FrogTissueSlicesTraceIntoSharedBoundaryRegions) {
  const std::string path = std::string(XSECT_SHARED_DATA) + "/labelmaps/frog_vtk/frogtissue.mhd";
  if (!fs::exists(path)) GTEST_SKIP() << "no " << path;
  IngestOptions o;
  o.slices = {40, 70};
  sections::ReadNotes notes;
  const auto t0 = std::chrono::steady_clock::now();
  const auto set = sections_from_label_volume(path, o, &notes);
  const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  ASSERT_EQ(set.sections.size(), 2u);
  std::size_t regions = 0;
  for (const auto& s : set.sections) {
    regions += s.regions.size();
    EXPECT_LT(std::fabs(s.origin.z - (s.id == "k040" ? 40 * 1.5 : 70 * 1.5)), 1e-9) << s.id;
  }
  EXPECT_GT(regions, 5u);
  EXPECT_GE(set.labels.size(), 5u);
  for (const auto& l : set.labels) EXPECT_TRUE(l.id >= 1 && l.id <= 29) << l.id;
  std::printf("frog: 2 slices, %zu regions, %zu vertices, %zu notes, %.2f s\n", regions,
              sections::count_vertices(set), notes.messages.size(), secs);
}

TEST_F(FramesFixture, CliIngestWritesSectionsJsonAndRejectsBadInputWithExitCode1) {
  const auto p = write_manifest(manifest(frame("f000", "f0.png", ", \"mask\": \"f0_mask.png\"")));
  const std::string out = (dir / "s.json").string();
  auto r = test::run_cli("ingest '" + p.string() + "' -o '" + out + "'");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto back = sections::read_sections_json(out);
  ASSERT_EQ(back.sections.size(), 1u);
  EXPECT_EQ(back.sections[0].regions.size(), 2u);
  const auto bad = write_manifest(manifest(frame("f9", "missing.png")), "bad.frames.json");
  r = test::run_cli("ingest '" + bad.string() + "' -o '" + out + "'");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("bad.frames.json"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("missing.png"), std::string::npos) << r.err;
  r = test::run_cli("ingest '" + p.string() + "' -o '" + out + "' --axis q");
  EXPECT_EQ(r.exit_code, 2);
}

TEST(LabelVolume, CliIngestSlicesAVolumeAndRefusesFrameOnlyFlagsForManifests) {
  const fs::path dir = test::fresh_dir("cli_volume");
  LabelVolume v;
  v.size = {6, 5, 4};
  v.values.assign(6 * 5 * 4, 0);
  for (int k = 0; k < 4; ++k)
    for (int j = 1; j <= 3; ++j)
      for (int i = 1; i <= 4; ++i) set(v, i, j, 1 + (k % 2), k);
  v.spacing = {0.5, 0.5, 2.0};
  write_label_volume(v, (dir / "vol.nrrd").string());
  const std::string out = (dir / "s.json").string();
  auto r = test::run_cli("ingest '" + (dir / "vol.nrrd").string() + "' --axis k --slices 1,3 -o '" + out + "'");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto back = sections::read_sections_json(out);
  ASSERT_EQ(back.sections.size(), 2u);
  EXPECT_EQ(back.sections[1].id, "k003");
  EXPECT_DOUBLE_EQ(back.sections[1].origin.z, 6.0);
  ASSERT_EQ(back.labels.size(), 1u);
  EXPECT_EQ(back.labels[0].id, 2);
  r = test::run_cli("ingest '" + (dir / "vol.nrrd").string() + "' --slices 9 -o '" + out + "'");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("vol.nrrd"), std::string::npos) << r.err;
  std::ofstream(dir / "m.frames.json") << "{}";
  r = test::run_cli("ingest '" + (dir / "m.frames.json").string() + "' --slices 1 -o '" + out + "'");
  EXPECT_EQ(r.exit_code, 2) << r.err;
}

TEST(LabelVolume, MergedIslandsAreListedStructurallyAndSummarisedByTheCli) {
  // 3 slices of 12 x 10 voxels at 0.5 x 0.5 mm: a big label-1 block with specks of labels 2
  // and 3 (1-3 voxels each) that min-island 4 merges: 5 islands in all.
  const fs::path dir = test::fresh_dir("cli_islands");
  LabelVolume v;
  v.size = {12, 10, 3};
  v.spacing = {0.5, 0.5, 2.0};
  v.values.assign(12 * 10 * 3, 0);
  for (int k = 0; k < 3; ++k)
    for (int j = 1; j <= 8; ++j)
      for (int i = 1; i <= 10; ++i) set(v, i, j, 1, k);
  set(v, 3, 3, 2, 0);                                     // k000: 1 px of label 2
  set(v, 7, 6, 2, 0), set(v, 8, 6, 2, 0), set(v, 9, 6, 2, 0);  // k000: 3 px of label 2
  set(v, 4, 4, 3, 1);                                     // k001: 1 px of label 3
  set(v, 2, 7, 2, 2), set(v, 6, 2, 3, 2);                 // k002: one of each
  write_label_volume(v, (dir / "vol.nrrd").string());

  std::vector<MergedIsland> islands;
  sections::ReadNotes notes;
  const auto set3 = sections_from_label_volume((dir / "vol.nrrd").string(), {}, &notes, &islands);
  EXPECT_EQ(set3.sections.size(), 3u);
  ASSERT_EQ(islands.size(), 5u);
  EXPECT_TRUE(notes.messages.empty()) << notes.messages[0];  // islands are not notes when listed
  std::size_t px = 0;
  for (const auto& m : islands) {
    px += m.pixels;
    EXPECT_EQ(m.into, 1);
    EXPECT_DOUBLE_EQ(m.area_mm2, 0.25 * double(m.pixels));
  }
  EXPECT_EQ(px, 7u);
  EXPECT_EQ(islands[0].section, "k000");
  // Without a list every island is a note (library default: nothing silent).
  sections::ReadNotes notes2;
  sections_from_label_volume((dir / "vol.nrrd").string(), {}, &notes2);
  EXPECT_EQ(notes2.messages.size(), 5u);
  const std::string sum = summarize_islands(islands, 2);
  EXPECT_NE(sum.find("5 islands merged (7 px, 1.75 mm² in all) in 3 sections"), std::string::npos) << sum;
  EXPECT_NE(sum.find("label 2: 3 islands, 5 px, 1.25 mm², in 2 sections"), std::string::npos) << sum;
  EXPECT_NE(sum.find("label 3: 2 islands, 2 px, 0.50 mm², in 2 sections"), std::string::npos) << sum;
  EXPECT_NE(sum.find("most islands: 'k000' 2, 'k002' 2, 'k001' 1"), std::string::npos) << sum;
  EXPECT_NE(sum.find("largest: section 'k000': island of label 2 (3 px"), std::string::npos) << sum;

  // CLI: summary on stderr, the full list in OUTPUT.islands.txt (or --islands FILE), every
  // island on stderr with --verbose.
  const std::string out = (dir / "s.json").string();
  auto r = test::run_cli("ingest '" + (dir / "vol.nrrd").string() + "' -o '" + out + "'");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.err.find("5 islands merged"), std::string::npos) << r.err;
  EXPECT_EQ(r.err.find("vol.nrrd: section 'k001': island"), std::string::npos) << r.err;  // no list lines
  const std::string list = test::slurp(dir / "s.islands.txt");
  EXPECT_EQ(std::count(list.begin(), list.end(), '\n'), 5) << list;
  EXPECT_NE(list.find("vol.nrrd: section 'k001': island of label 3 (1 px"), std::string::npos) << list;
  EXPECT_NE(r.err.find("s.islands.txt"), std::string::npos) << r.err;
  r = test::run_cli("ingest '" + (dir / "vol.nrrd").string() + "' -o '" + out + "' --verbose --islands '" +
                    (dir / "all.txt").string() + "'");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.err.find("vol.nrrd: section 'k001': island of label 3 (1 px"), std::string::npos) << r.err;
  EXPECT_EQ(test::slurp(dir / "all.txt"), list);
  fs::remove_all(dir);
}

TEST_F(FramesFixture, EveryNthFrameIsKeptInManifestOrderAndTheOthersAreNotRead) {
  // Frames 1 and 3 name images that do not exist: with --every 2 they are not read.
  const auto p = write_manifest(manifest(frame("a", "f0.png") + "," + frame("b", "missing.png") + "," +
                                         frame("c", "f1.png") + "," + frame("d", "missing.png") + "," +
                                         frame("e", "f0.png", ", \"mask\": \"f0_mask.png\"")));
  IngestOptions o;
  o.every = 2;
  const auto set = sections_from_frames(p.string(), o);
  ASSERT_EQ(set.sections.size(), 3u);
  EXPECT_EQ(set.sections[0].id, "a");
  EXPECT_EQ(set.sections[1].id, "c");
  EXPECT_EQ(set.sections[2].id, "e");
  o.every = 1;  // all frames: the missing image is an error naming it
  expect_input_error([&] { sections_from_frames(p.string(), o); }, {"m.frames.json", "missing.png"});
  o.every = -3;
  expect_input_error([&] { sections_from_frames(p.string(), o); }, {"m.frames.json", "--every", "-3"});

  // CLI: the same selection; --every 0 is refused as a usage error.
  const auto q = write_manifest(manifest(frame("a", "f0.png", ", \"mask\": \"f0_mask.png\"") + "," +
                                         frame("b", "missing.png")), "two.frames.json");
  const std::string out = (dir / "s.json").string();
  auto r = test::run_cli("ingest '" + q.string() + "' --every 2 -o '" + out + "'");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(sections::read_sections_json(out).sections.size(), 1u);
  r = test::run_cli("ingest '" + q.string() + "' -o '" + out + "'");
  EXPECT_EQ(r.exit_code, 1) << r.err;
  r = test::run_cli("ingest '" + q.string() + "' --every 0 -o '" + out + "'");
  EXPECT_EQ(r.exit_code, 2) << r.err;
}
