// Label image I/O with ITK (label_image_io.h). The only ITK translation unit of xsect;
// it must never include CGAL (LIBRARY-NOTES.md: ITK's bundled Eigen clashes with CGAL's).
#include "xsect/ingest/label_image_io.h"

#include <itkImage.h>
#include <itkImageFileReader.h>
#include <itkImageFileWriter.h>
#include <itkImageIOBase.h>
#include <itkImageIOFactory.h>
#include <itkImageRegionConstIterator.h>
#include <itkImageRegionIterator.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <filesystem>
#include <limits>

#include "internal/inrimage.h"
#include "xsect/common/errors.h"

namespace xsect::ingest {
namespace {

using Image3I = itk::Image<std::int32_t, 3>;
using Image3D = itk::Image<double, 3>;

/// ITK's descriptions run over several indented lines; the CLI prints errors on one.
std::string one_line(const char* text) {
  std::string out;
  bool space = false;
  for (const char* c = text; *c; ++c) {
    if (std::isspace(static_cast<unsigned char>(*c))) {
      space = !out.empty();
      continue;
    }
    if (space) out += ' ';
    space = false;
    out += *c;
  }
  return out;
}

[[noreturn]] void fail(const std::string& path, const std::string& problem,
                       const std::string& hint = {}) {
  throw InputError(path, std::nullopt, "image", problem, hint);
}

template <class ImageT>
typename ImageT::Pointer read_as(const std::string& path) {
  auto reader = itk::ImageFileReader<ImageT>::New();
  reader->SetFileName(path);
  try {
    reader->Update();
  } catch (const itk::ExceptionObject& e) {
    fail(path, std::string("unreadable image: ") + one_line(e.GetDescription()));
  }
  return reader->GetOutput();
}

template <class ImageT>
void copy_geometry(const ImageT* img, LabelVolume& v) {
  const auto sz = img->GetLargestPossibleRegion().GetSize();
  for (int d = 0; d < 3; ++d) v.size[d] = int(sz[d]);
  const auto o = img->GetOrigin();
  v.origin = {o[0], o[1], o[2]};
  for (int d = 0; d < 3; ++d) v.spacing[d] = img->GetSpacing()[d];
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) v.direction[r][c] = img->GetDirection()[r][c];
}

bool ends_with(std::string s, const std::string& suf) {
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return std::tolower(c); });
  return s.size() >= suf.size() && s.compare(s.size() - suf.size(), suf.size(), suf) == 0;
}

template <class PixelT, unsigned D>
void write_as(const LabelVolume& vol, const std::string& path) {
  using ImageT = itk::Image<PixelT, D>;
  auto img = ImageT::New();
  typename ImageT::SizeType size;
  typename ImageT::PointType origin;
  typename ImageT::SpacingType spacing;
  typename ImageT::DirectionType dir;
  const double o[3] = {vol.origin.x, vol.origin.y, vol.origin.z};
  for (unsigned d = 0; d < D; ++d) {
    size[d] = vol.size[d];
    origin[d] = o[d];
    spacing[d] = vol.spacing[d];
    for (unsigned c = 0; c < D; ++c) dir[d][c] = vol.direction[d][c];
  }
  img->SetRegions(typename ImageT::RegionType(size));
  img->SetOrigin(origin);
  img->SetSpacing(spacing);
  img->SetDirection(dir);
  img->Allocate();
  itk::ImageRegionIterator<ImageT> it(img, img->GetLargestPossibleRegion());
  std::size_t i = 0;
  for (it.GoToBegin(); !it.IsAtEnd(); ++it) it.Set(static_cast<PixelT>(vol.values[i++]));
  auto writer = itk::ImageFileWriter<ImageT>::New();
  writer->SetFileName(path);
  writer->SetInput(img);
  try {
    writer->Update();
  } catch (const itk::ExceptionObject& e) {
    fail(path, std::string("cannot write image: ") + one_line(e.GetDescription()));
  }
}

}  // namespace

Point3 LabelVolume::index_to_world(double i, double j, double k) const {
  const double s[3] = {spacing[0] * i, spacing[1] * j, spacing[2] * k};
  Point3 p = origin;
  p.x += direction[0][0] * s[0] + direction[0][1] * s[1] + direction[0][2] * s[2];
  p.y += direction[1][0] * s[0] + direction[1][1] * s[1] + direction[1][2] * s[2];
  p.z += direction[2][0] * s[0] + direction[2][1] * s[1] + direction[2][2] * s[2];
  return p;
}

LabelVolume read_label_volume(const std::string& path) {
  if (!std::filesystem::exists(path)) fail(path, "file not found");
  if (detail::is_inrimage_path(path)) return detail::read_inrimage(path);  // ITK 5.2 has no reader
  itk::ImageIOBase::Pointer io =
      itk::ImageIOFactory::CreateImageIO(path.c_str(), itk::IOFileModeEnum::ReadMode);
  if (!io) fail(path, "unreadable image (no reader for this file)",
                "use PNG, NIfTI, NRRD, MetaImage or INRIMAGE");
  try {
    io->SetFileName(path);
    io->ReadImageInformation();
  } catch (const itk::ExceptionObject& e) {
    fail(path, std::string("unreadable image: ") + one_line(e.GetDescription()));
  }
  if (io->GetNumberOfComponents() != 1)
    fail(path, "image has " + std::to_string(io->GetNumberOfComponents()) +
                   " components per pixel; a label image has one",
         "save the labels as a grey image");
  const unsigned dim = io->GetNumberOfDimensions();
  if (dim > 3) {
    for (unsigned d = 3; d < dim; ++d)
      if (io->GetDimensions(d) != 1)
        fail(path, "image has " + std::to_string(dim) + " dimensions; at most 3 are supported");
  }
  LabelVolume v;
  v.file_dimension = int(std::min(dim, 3u));
  v.has_header_geometry = !ends_with(path, ".png");
  using C = itk::IOComponentEnum;
  const C ct = io->GetComponentType();
  const bool exact_int = ct == C::UCHAR || ct == C::CHAR || ct == C::USHORT || ct == C::SHORT ||
                         ct == C::INT;
  if (exact_int) {
    auto img = read_as<Image3I>(path);
    copy_geometry(img.GetPointer(), v);
    v.values.assign(img->GetBufferPointer(),
                    img->GetBufferPointer() + img->GetLargestPossibleRegion().GetNumberOfPixels());
  } else {
    auto img = read_as<Image3D>(path);
    copy_geometry(img.GetPointer(), v);
    const std::size_t n = img->GetLargestPossibleRegion().GetNumberOfPixels();
    v.values.resize(n);
    const double* p = img->GetBufferPointer();
    for (std::size_t i = 0; i < n; ++i) {
      const double x = p[i];
      if (!(x == std::floor(x)) || x < double(std::numeric_limits<std::int32_t>::min()) ||
          x > double(std::numeric_limits<std::int32_t>::max())) {
        const std::size_t i0 = i % std::size_t(v.size[0]);
        const std::size_t i1 = (i / std::size_t(v.size[0])) % std::size_t(v.size[1]);
        const std::size_t i2 = i / (std::size_t(v.size[0]) * std::size_t(v.size[1]));
        fail(path, "voxel (" + std::to_string(i0) + ", " + std::to_string(i1) + ", " +
                       std::to_string(i2) + ") holds " + std::to_string(x) +
                       ", not an integer label in the int32 range",
             "labels must be integers");
      }
      v.values[i] = static_cast<std::int32_t>(x);
    }
  }
  return v;
}

void write_label_volume(const LabelVolume& vol, const std::string& path) {
  const std::size_t n = std::size_t(vol.size[0]) * vol.size[1] * vol.size[2];
  if (n == 0 || vol.values.size() != n) fail(path, "volume is empty or its size does not match");
  if (detail::is_inrimage_path(path))
    fail(path, "INRIMAGE is read only", "write .nrrd, .nhdr, .nii, .nii.gz, .mha or .mhd");
  const auto [lo, hi] = std::minmax_element(vol.values.begin(), vol.values.end());
  if (ends_with(path, ".png")) {
    if (vol.size[2] != 1) fail(path, "PNG holds one 2D image; the volume has several slices");
    if (*lo < 0 || *hi > 65535) fail(path, "PNG label values must be 0..65535");
    if (*hi <= 255) write_as<std::uint8_t, 2>(vol, path);
    else write_as<std::uint16_t, 2>(vol, path);
    return;
  }
  if (*lo >= 0 && *hi <= 255) write_as<std::uint8_t, 3>(vol, path);
  else if (*lo >= 0 && *hi <= 65535) write_as<std::uint16_t, 3>(vol, path);
  else write_as<std::int32_t, 3>(vol, path);
}

}  // namespace xsect::ingest
