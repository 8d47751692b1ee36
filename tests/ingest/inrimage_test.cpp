// INRIMAGE-4 label volumes (.inr, .inr.gz: CGAL's 3D image format, e.g. the shared liver),
// read by xsect's own reader since ITK 5.2 has none. Files are written byte by byte here.
#include <gtest/gtest.h>

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <map>

#include "common/run_cli.h"
#include "xsect/common/errors.h"
#include "xsect/ingest/ingest.h"
#include "xsect/ingest/label_image_io.h"

using namespace xsect;
using namespace xsect::ingest;
using namespace xsect::test;
namespace fs = std::filesystem;

namespace {

/// Header fields, padded to 256 bytes, then `data` as given (already in file byte order).
void write_inr(const fs::path& p, const std::string& fields, const std::string& data) {
  std::string h = "#INRIMAGE-4#{\n" + fields;
  const std::string end = "##}\n";
  h.append(256 - h.size() - end.size(), '\n');
  h += end;
  std::ofstream(p, std::ios::binary) << h << data;
}

std::string be16(const std::vector<std::uint16_t>& v) {
  std::string s;
  for (std::uint16_t x : v) s += char(x >> 8), s += char(x & 0xff);
  return s;
}

std::string error_of(const fs::path& p) {
  try {
    read_label_volume(p.string());
  } catch (const InputError& e) {
    return e.what();
  }
  return "no error";
}

}  // namespace

TEST(Inrimage, BigEndian16BitVolumeKeepsValuesSpacingAndTranslation) {
  const fs::path d = fresh_dir("inr_be16");
  // 3 x 2 x 2 voxels, x fastest; 300 needs the second byte.
  const std::vector<std::uint16_t> vals = {0, 1, 2, 3, 300, 5, 6, 7, 8, 9, 10, 11};
  write_inr(d / "v.inr",
            "XDIM=3\nYDIM=2\nZDIM=2\nVDIM=1\nTYPE=unsigned fixed\nPIXSIZE=16 bits\nSCALE=2**0\n"
            "CPU=sun\nVX=0.5\nVY=0.25\nVZ=2\nTX=1\nTY=-2\nTZ=3.5\n",
            be16(vals));
  ASSERT_TRUE(is_label_volume_path((d / "v.inr").string()));
  ASSERT_TRUE(is_label_volume_path("liver.INR.GZ"));
  const LabelVolume v = read_label_volume((d / "v.inr").string());
  EXPECT_EQ(v.size, (std::array<int, 3>{3, 2, 2}));
  ASSERT_EQ(v.values.size(), vals.size());
  for (std::size_t i = 0; i < vals.size(); ++i) EXPECT_EQ(v.values[i], std::int32_t(vals[i])) << i;
  EXPECT_EQ(v.at(1, 1, 0), 300);
  EXPECT_EQ(v.spacing, (std::array<double, 3>{0.5, 0.25, 2}));
  const Point3 c = v.index_to_world(2, 1, 1);
  EXPECT_EQ(c.x, 2.0);
  EXPECT_EQ(c.y, -1.75);
  EXPECT_EQ(c.z, 5.5);
  EXPECT_EQ(v.file_dimension, 3);

  // The CLI slices it like any label volume (two labelled slices along k).
  const CliResult r = run_cli("ingest '" + (d / "v.inr").string() + "' --min-island 0 -o '" +
                              (d / "s.json").string() + "'");
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(fs::exists(d / "s.json"));
}

TEST(Inrimage, DefectsAreInputErrorsNamingTheFileAndTheField) {
  const fs::path d = fresh_dir("inr_bad");
  const std::string ok = "XDIM=2\nYDIM=2\nZDIM=1\nTYPE=unsigned fixed\nPIXSIZE=8 bits\nCPU=decm\n";
  write_inr(d / "t.inr", ok, std::string(3, '\1'));
  EXPECT_NE(error_of(d / "t.inr").find("truncated INRIMAGE data: 3 of 4 bytes"), std::string::npos)
      << error_of(d / "t.inr");
  EXPECT_NE(error_of(d / "t.inr").find("t.inr"), std::string::npos);
  std::ofstream(d / "n.inr") << "P5 2 2 255\n";
  EXPECT_NE(error_of(d / "n.inr").find("not an INRIMAGE file"), std::string::npos);
  write_inr(d / "rgb.inr", ok + "VDIM=3\n", std::string(12, '\1'));
  EXPECT_NE(error_of(d / "rgb.inr").find("3 components per voxel"), std::string::npos);
  write_inr(d / "rot.inr", ok + "RX=0.1\n", std::string(4, '\1'));
  EXPECT_NE(error_of(d / "rot.inr").find("rotated INRIMAGE"), std::string::npos);
  write_inr(d / "nox.inr", "YDIM=2\nZDIM=1\nTYPE=unsigned fixed\nPIXSIZE=8 bits\n", std::string(4, '\1'));
  EXPECT_NE(error_of(d / "nox.inr").find("no XDIM"), std::string::npos);
  write_inr(d / "f.inr", "XDIM=2\nYDIM=1\nZDIM=1\nTYPE=float\nPIXSIZE=32 bits\nCPU=pc\n",
            std::string("\0\0\0\x3f\0\0\x80\x3f", 8));  // 0.5f, 1.0f little endian
  EXPECT_NE(error_of(d / "f.inr").find("voxel (0, 0, 0) holds 0.5"), std::string::npos) << error_of(d / "f.inr");
  write_inr(d / "c.inr", ok + "VX=abc\n", std::string(4, '\1'));
  EXPECT_NE(error_of(d / "c.inr").find("VX='abc'"), std::string::npos);
  // Read only: writing one is refused before ITK is asked.
  LabelVolume v;
  v.size = {1, 1, 1};
  v.values = {1};
  try {
    write_label_volume(v, (d / "w.inr").string());
    ADD_FAILURE() << "wrote an INRIMAGE";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("read only"), std::string::npos);
  }
}

TEST(Inrimage, SharedCgalLiverGzipVolumeHasTheVoxelCountsOfItsRawBytes) {
  const fs::path p = fs::path(XSECT_SHARED_DATA) / "labelmaps/cgal/cgal_liver.inr.gz";
  if (!fs::exists(p)) GTEST_SKIP() << "no " << p;
  const LabelVolume v = read_label_volume(p.string());
  EXPECT_EQ(v.size, (std::array<int, 3>{438, 353, 165}));
  EXPECT_EQ(v.spacing[0], 0.617188);
  EXPECT_EQ(v.spacing[2], 1.33333);
  std::map<std::int32_t, std::size_t> count;
  for (std::int32_t x : v.values) ++count[x];
  // Counted from the decompressed bytes with Python's gzip module.
  const std::map<std::int32_t, std::size_t> expected = {
      {0, 22019024}, {84, 2}, {85, 17702}, {127, 314086}, {255, 3160496}};
  EXPECT_EQ(count, expected);
  EXPECT_EQ(v.at(200, 150, 80), 255);
}
