// PLUS sequence metafiles: composed ImageToReference poses and labelled sequences.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>

#include "common/run_cli.h"
#include "xsect/common/errors.h"
#include "xsect/ingest/label_image_io.h"
#include "xsect/ingest/plus_sequence.h"

using namespace xsect;
using namespace xsect::ingest;
namespace fs = std::filesystem;

namespace {
Point3 apply(const Matrix4& m, double c, double r) {
  return {m[0][0] * c + m[0][1] * r + m[0][3], m[1][0] * c + m[1][1] * r + m[1][3],
          m[2][0] * c + m[2][1] * r + m[2][3]};
}
}  // namespace

TEST(PlusSequence, SpinePhantomFramesLandInsideThePlusReconstructionExtent) {
  const std::string dir = std::string(XSECT_SHARED_DATA) + "/ultrasound_plus/";
  const std::string seq = dir + "SpinePhantomFreehand.igs.mha", rec = dir + "SpinePhantomFreehandReconstructed.mha";
  if (!fs::exists(seq) || !fs::exists(rec)) GTEST_SKIP() << "no PLUS data";
  const PlusConfig cfg = read_plus_config(std::string(XSECT_TESTDATA) + "/ingest/SpinePhantomFreehand.plus-config.json");
  sections::ReadNotes notes;
  const PlusSequencePoses poses = read_plus_sequence_poses(seq, cfg, &notes);
  EXPECT_EQ(poses.size[0], 820);
  EXPECT_EQ(poses.size[1], 616);
  ASSERT_EQ(poses.frames.size(), 21u) << (notes.messages.empty() ? "" : notes.messages[0]);
  const LabelVolume v = read_label_volume(rec);
  double lo[3], hi[3];
  const double o[3] = {v.origin.x, v.origin.y, v.origin.z};
  for (int d = 0; d < 3; ++d) {
    lo[d] = o[d] - 0.5 * v.spacing[d];
    hi[d] = o[d] + (v.size[d] - 0.5) * v.spacing[d];
  }
  double blo[3] = {1e300, 1e300, 1e300}, bhi[3] = {-1e300, -1e300, -1e300};
  const double tol = 1.0;  // mm: PLUS rounds its extent to whole output voxels
  for (const PlusFrame& f : poses.frames)
    for (double c : {-0.5, 819.5})
      for (double r : {-0.5, 615.5}) {
        const Point3 p = apply(f.image_to_reference, c, r);
        const double x[3] = {p.x, p.y, p.z};
        for (int d = 0; d < 3; ++d) {
          EXPECT_GE(x[d], lo[d] - tol) << "frame " << f.index << " axis " << d;
          EXPECT_LE(x[d], hi[d] + tol) << "frame " << f.index << " axis " << d;
          blo[d] = std::min(blo[d], x[d]);
          bhi[d] = std::max(bhi[d], x[d]);
        }
      }
  // ... and they fill it: the frames' bounding box is the reconstruction's extent.
  for (int d = 0; d < 3; ++d) {
    EXPECT_NEAR(blo[d], lo[d], 2.0) << "axis " << d;
    EXPECT_NEAR(bhi[d], hi[d], 2.0) << "axis " << d;
  }
}

TEST(PlusSequence, LabelledSequenceGivesOneSectionPerValidFrameAndNotesSkippedOnes) {
  const fs::path dir = test::fresh_dir("plus_labelled");
  // 4x3 pixels, 2 frames, uncompressed uchar; frame 1's probe pose is INVALID.
  std::ofstream f(dir / "seg.igs.mha", std::ios::binary);
  f << "ObjectType = Image\nNDims = 3\nBinaryData = True\nBinaryDataByteOrderMSB = False\n"
       "CompressedData = False\nDimSize = 4 3 2\nElementSpacing = 1 1 1\nElementType = MET_UCHAR\n"
       "Offset = 0 0 0\nTransformMatrix = 1 0 0 0 1 0 0 0 1\nUltrasoundImageOrientation = MF\n"
       "Seq_Frame0000_ProbeToTrackerTransform = 1 0 0 10 0 1 0 20 0 0 1 30 0 0 0 1\n"
       "Seq_Frame0000_ProbeToTrackerTransformStatus = OK\n"
       "Seq_Frame0000_ReferenceToTrackerTransform = 0 -1 0 0 1 0 0 0 0 0 1 5 0 0 0 1\n"
       "Seq_Frame0000_ReferenceToTrackerTransformStatus = OK\n"
       "Seq_Frame0001_ProbeToTrackerTransform = 1 0 0 10 0 1 0 20 0 0 1 30 0 0 0 1\n"
       "Seq_Frame0001_ProbeToTrackerTransformStatus = INVALID\n"
       "Seq_Frame0001_ReferenceToTrackerTransform = 1 0 0 0 0 1 0 0 0 0 1 0 0 0 0 1\n"
       "ElementDataFile = LOCAL\n";
  const unsigned char px[24] = {0, 1, 1, 0, 0, 1, 1, 0, 0, 0, 0, 0,  // frame 0
                                2, 2, 2, 2, 2, 2, 2, 2, 2, 2, 2, 2};
  f.write(reinterpret_cast<const char*>(px), sizeof px);
  f.close();
  std::ofstream(dir / "cfg.json") << "{\"format\": \"xsect-plus-config\", \"version\": 1, \"image_to_probe\": "
                                     "[[0.5,0,0,1],[0,0.5,0,2],[0,0,0.5,3],[0,0,0,1]]}";
  IngestOptions o;
  o.trace.min_island_px = 0;
  sections::ReadNotes notes;
  const auto set = sections_from_plus_sequence((dir / "seg.igs.mha").string(), (dir / "cfg.json").string(), o, &notes);
  ASSERT_EQ(set.sections.size(), 1u);
  EXPECT_EQ(set.sections[0].id, "frame0000");
  ASSERT_EQ(notes.messages.size(), 1u);
  EXPECT_NE(notes.messages[0].find("frame 1 skipped: ProbeToTrackerTransformStatus = INVALID"), std::string::npos)
      << notes.messages[0];
  // ImageToReference = inv(R) * P * I: pixel (c, r) -> probe (1 + c/2, 2 + r/2, 3) ->
  // tracker (11 + c/2, 22 + r/2, 33) -> reference (y, -x, z - 5) = (22 + r/2, -11 - c/2, 28).
  const auto& s = set.sections[0];
  EXPECT_LT(norm(s.origin - Point3{22, -11, 28}), 1e-12);
  ASSERT_EQ(s.regions.size(), 1u);
  bool found = false;
  for (const Point2& q : s.regions[0].shape.outer)  // label 1 block corner (0.5, -0.5) px
    found |= norm(s.to_world(q) - Point3{22 - 0.25, -11 - 0.25, 28}) < 1e-12;
  EXPECT_TRUE(found);
  // A missing config file or a broken matrix names the file.
  EXPECT_THROW(sections_from_plus_sequence((dir / "seg.igs.mha").string(), (dir / "none.json").string()), InputError);
}

TEST(PlusSequence, PosesOnlyAndPlaceholderSequencesAreNamedNotTracedToNothing) {
  // Found by the session-9 sweep: ingesting a poses-only recording said "ITK ERROR:
  // MetaImageIO: Unknown component type"; slicing along the curvilinear simulator's poses
  // took its 1x1 placeholder images as the frame size and wrote 15 one-pixel frames.
  const fs::path us = fs::path(XSECT_SHARED_DATA) / "ultrasound_plus";
  const fs::path poses_only = us / "SlidingProbeTrackingData.igs.mha";
  const fs::path placeholders = us / "UsSimulatorOutputSpinePhantom2CurvilinearBaselineNoUS.igs.mha";
  if (!fs::exists(poses_only) || !fs::exists(placeholders)) GTEST_SKIP() << "no PLUS data";
  const fs::path d = test::fresh_dir("plus_no_images");
  const std::string cfg = std::string(XSECT_TESTDATA) + "/ingest/SpinePhantomFreehand.plus-config.json";
  auto r = test::run_cli("ingest '" + poses_only.string() + "' --plus-config '" + cfg + "' -o '" +
                         (d / "s.json").string() + "'");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("SlidingProbeTrackingData.igs.mha: field 'DimSize': the sequence holds poses but no "
                       "images (DimSize 0 0 85)"),
            std::string::npos)
      << r.err;
  // A closed box around the poses to slice (the mesh does not matter for the size check).
  std::ofstream(d / "box.obj") << "v -500 -500 -500\nv 500 -500 -500\nv 500 500 -500\nv -500 500 -500\n"
                                  "v -500 -500 500\nv 500 -500 500\nv 500 500 500\nv -500 500 500\n"
                                  "f 1 3 2\nf 1 4 3\nf 5 6 7\nf 5 7 8\nf 1 2 6\nf 1 6 5\n"
                                  "f 2 3 7\nf 2 7 6\nf 3 4 8\nf 3 8 7\nf 4 1 5\nf 4 5 8\n";
  const std::string slice = "-q slice '" + (d / "box.obj").string() + "' --planes 'tracked:" +
                            placeholders.string() + "' --plus-config '" + cfg + "' -o '" + (d / "fr").string() + "'";
  r = test::run_cli(slice);
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("the sequence's images are 1x1 placeholders"), std::string::npos) << r.err;
  r = test::run_cli(slice + " --size 40x30");
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(fs::exists(d / "fr" / "frames.frames.json"));
}
