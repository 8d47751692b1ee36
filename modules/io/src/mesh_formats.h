#pragma once
/// Private to xsect::io: one reader and one writer per surface format, and the helpers they
/// share. The public entry points (mesh_io.h) dispatch here by extension. Only
/// vtp_io.cpp includes VTK; STL, PLY and OBJ are written and parsed here directly, so
/// every byte is under our control (vtkPLYWriter drops label arrays, LIBRARY-NOTES.md).
#include <algorithm>
#include <array>
#include <cstdint>
#include <cstring>
#include <ostream>
#include <string>

#include "xsect/common/errors.h"
#include "xsect/meshing/interface_mesh.h"

namespace xsect::io::detail {

using meshing::LabelSurface;

// Writers throw InputError("cannot write") naming the path when the file cannot be created.
void write_stl(const LabelSurface& s, const std::string& path);
void write_ply(const LabelSurface& s, const std::string& path, const std::array<double, 3>& rgb);
void write_obj(const LabelSurface& s, const std::string& path);
void write_surface_vtp(const LabelSurface& s, const std::string& path,
                       const std::array<double, 3>& rgb);

// Readers throw InputError naming the path: missing file, wrong format, non-triangle
// faces, indices out of range, non-finite coordinates. `label` is taken from the file where
// the format stores one (PLY face property `label`, VTP array `label`), else 0.
LabelSurface read_stl(const std::string& path);  ///< binary or ASCII; welds equal points
LabelSurface read_ply(const std::string& path);  ///< ascii / binary little / big endian
LabelSurface read_obj(const std::string& path);
LabelSurface read_surface_vtp(const std::string& path);
LabelSurface read_off(const std::string& path);  ///< ASCII OFF, read only (CGAL's sample meshes)

/// Throws InputError(path, field, ...) unless every coordinate is finite and every index
/// refers to a vertex. Shared by all readers.
void check_surface(const LabelSurface& s, const std::string& path);

[[noreturn]] inline void fail(const std::string& path, const std::string& field,
                              const std::string& problem, const std::string& hint = {}) {
  throw InputError(path, std::nullopt, field, problem, hint);
}

/// 8-bit colour channel from [0, 1] (clamped, rounded).
inline std::uint8_t to_byte(double c) {
  if (!(c > 0)) return 0;
  if (c >= 1) return 255;
  return static_cast<std::uint8_t>(c * 255.0 + 0.5);
}

/// Byte order of binary STL and binary-little-endian PLY, independent of the host's.
inline bool host_is_little_endian() {
  const std::uint16_t one = 1;
  unsigned char b;
  std::memcpy(&b, &one, 1);
  return b == 1;
}

template <class T>
void put_le(std::ostream& out, T v) {
  unsigned char b[sizeof(T)];
  std::memcpy(b, &v, sizeof(T));
  if (!host_is_little_endian()) std::reverse(b, b + sizeof(T));
  out.write(reinterpret_cast<const char*>(b), sizeof(T));
}

template <class T>
T get_le(const unsigned char* p) {
  unsigned char b[sizeof(T)];
  std::memcpy(b, p, sizeof(T));
  if (!host_is_little_endian()) std::reverse(b, b + sizeof(T));
  T v;
  std::memcpy(&v, b, sizeof(T));
  return v;
}

}  // namespace xsect::io::detail
