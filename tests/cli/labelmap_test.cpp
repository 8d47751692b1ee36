// `xsect reconstruct --labelmap REF`: the reconstruction as a label volume on REF's grid.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

#include "common/run_cli.h"
#include "xsect/ingest/label_image_io.h"
#include "xsect/sections/io.h"

namespace fs = std::filesystem;
using namespace xsect;

TEST(ReconstructLabelmap, WritesTheLabelsOnTheReferenceGrid) {
  const fs::path dir = test::fresh_dir("labelmap");
  // Two full axial sections at z = 0 and z = 4, each with the square [-5, 5]^2 of label 1.
  sections::SectionSet s;
  s.labels = {{1, "tissue", {0.8, 0.2, 0.2}}};
  for (double z : {0.0, 4.0}) {
    sections::Section sec;
    sec.id = "z" + std::to_string(static_cast<int>(z));
    sec.origin = {0, 0, z};
    sec.regions.push_back({1, {{{-5, -5}, {5, -5}, {5, 5}, {-5, 5}}, {}}});
    s.sections.push_back(sec);
  }
  sections::write_sections_json(s, (dir / "in.json").string());
  // Reference grid: 1 mm voxels, centres at x, y in -9.5..9.5, z in 0.5..3.5.
  ingest::LabelVolume ref;
  ref.size = {20, 20, 4};
  ref.origin = {-9.5, -9.5, 0.5};
  ref.spacing = {1, 1, 1};
  ref.direction = {{{1, 0, 0}, {0, 1, 0}, {0, 0, 1}}};
  ref.file_dimension = 3;
  ref.has_header_geometry = true;
  ref.values.assign(20 * 20 * 4, 0);
  ingest::write_label_volume(ref, (dir / "ref.nrrd").string());

  // --fair none: the asserted prism is the exact partition's (light fairing, the default,
  // rounds the prism's edges inward by more than half a voxel, docs/fairing.md).
  auto r = test::run_cli("-q reconstruct '" + (dir / "in.json").string() + "' -o '" +
                         (dir / "out").string() + "' --fair none --labelmap '" +
                         (dir / "ref.nrrd").string() + "'");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const ingest::LabelVolume lm = ingest::read_label_volume((dir / "out" / "labelmap.nrrd").string());
  ASSERT_EQ(lm.size, ref.size);
  EXPECT_EQ(lm.origin, ref.origin);
  EXPECT_EQ(lm.spacing, ref.spacing);
  // Between the two sections the square's prism is label 1 (both fronts carry it), outside 0.
  std::size_t ones = 0;
  for (int k = 0; k < 4; ++k)
    for (int j = 0; j < 20; ++j)
      for (int i = 0; i < 20; ++i) {
        const double x = -9.5 + i, y = -9.5 + j;
        const std::int32_t l = lm.values[i + 20 * (j + 20 * k)];
        ones += l == 1;
        if (std::abs(x) < 5 && std::abs(y) < 5) {
          EXPECT_EQ(l, 1) << x << " " << y << " " << k;
        }
        if (std::abs(x) > 6 || std::abs(y) > 6) {
          EXPECT_EQ(l, 0) << x << " " << y << " " << k;
        }
      }
  EXPECT_GE(ones, 10u * 10u * 4u);

  r = test::run_cli("-q reconstruct '" + (dir / "in.json").string() + "' -o '" +
                    (dir / "out2").string() + "' --labelmap '" + (dir / "in.json").string() + "'");
  EXPECT_EQ(r.exit_code, 1) << r.err;
  EXPECT_NE(r.err.find("in.json"), std::string::npos) << r.err;
}
