#pragma once
/// INRIMAGE-4 label volumes (`.inr`, `.inr.gz`): the format of CGAL's 3D image samples
/// (e.g. the liver of the shared data). ITK 5.2 has no reader for it, so xsect reads it
/// here: a text header of 256-byte blocks ("#INRIMAGE-4#{" ... "##}"), then the voxels,
/// x fastest; gzip-compressed or not (zlib). No ITK in this file.
#include <string>

#include "xsect/ingest/label_image_io.h"

namespace xsect::ingest::detail {

/// True for paths ending in .inr or .inr.gz (any case).
bool is_inrimage_path(const std::string& path);

/// Reads an INRIMAGE-4 volume: XDIM, YDIM, ZDIM, VDIM = 1, TYPE (unsigned fixed, signed
/// fixed, float), PIXSIZE (8/16/32 bits, float 32/64), CPU (decm, alpha, pc: little endian;
/// sun, sgi: big endian), voxel size VX, VY, VZ (default 1) and translation TX, TY, TZ
/// (default 0) as the origin; identity direction (INRIMAGE has no rotation field that xsect
/// reads: a non-zero RX, RY or RZ is refused). Values must be integers in the int32 range.
/// Throws InputError naming `path` (field "image") for anything else, a truncated header or
/// truncated data. Cost: one pass over the voxels, 4 bytes per voxel plus the raw data.
LabelVolume read_inrimage(const std::string& path);

}  // namespace xsect::ingest::detail
