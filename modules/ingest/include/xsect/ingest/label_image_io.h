#pragma once
/// xsect::ingest label image I/O: 2D label images and 3D label volumes with their header
/// geometry (origin, spacing, direction cosines; LPS mm as ITK reports them). ITK is used in
/// src/label_image_io.cpp only and never leaks into this header.
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "xsect/common/geometry.h"

namespace xsect::ingest {

/// A label image of up to 3 dimensions (2D images have size[2] == 1). Voxel (i, j, k) has
/// index i + size[0]*(j + size[1]*k). World position of voxel centre (i, j, k):
///   origin + direction · (spacing[0]*i, spacing[1]*j, spacing[2]*k)
/// (ITK's TransformIndexToPhysicalPoint), direction[r][c] = row r, column c.
struct LabelVolume {
  std::array<int, 3> size{0, 0, 0};
  std::vector<std::int32_t> values;
  Point3 origin;
  std::array<double, 3> spacing{1, 1, 1};
  std::array<std::array<double, 3>, 3> direction{{{1, 0, 0}, {0, 1, 0}, {0, 0, 1}}};
  int file_dimension = 3;          ///< dimension stored in the file (2 for PNG)
  bool has_header_geometry = true;  ///< false for formats without geometry (PNG)

  std::int32_t at(int i, int j, int k) const {
    return values[std::size_t(i) + std::size_t(size[0]) * (std::size_t(j) + std::size_t(size[1]) * k)];
  }
  Point3 index_to_world(double i, double j, double k) const;
  Vector3 direction_column(int c) const { return {direction[0][c], direction[1][c], direction[2][c]}; }
};

/// Reads a grey (one component) label image: PNG (8/16-bit), NIfTI (.nii, .nii.gz), NRRD
/// (.nrrd, .nhdr), MetaImage (.mha, .mhd), INRIMAGE-4 (.inr, .inr.gz: read without ITK,
/// identity direction). Integer pixel types are read exactly; float or
/// 32/64-bit pixel types must hold integers in the int32 range.
/// Throws InputError naming `path` (field "image"): missing or unreadable file, more than
/// one component (RGB), more than 3 dimensions, non-integer or out-of-range values.
/// Cost: one pass over the voxels; memory 4 bytes per voxel (8 during float conversion).
LabelVolume read_label_volume(const std::string& path);

/// Writes `vol` by extension: .png (size[2] must be 1, values 0..65535; 8-bit if all <= 255),
/// .nrrd/.nhdr/.nii/.nii.gz/.mha/.mhd (3D, with origin/spacing/direction; the smallest of
/// uint8, uint16, int32 that holds the values). Throws InputError if it cannot.
/// For tests and for `xsect slice`; not a general image writer.
void write_label_volume(const LabelVolume& vol, const std::string& path);

}  // namespace xsect::ingest
