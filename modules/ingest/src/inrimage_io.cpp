// INRIMAGE-4 reader (internal/inrimage.h). Plain C++ and zlib; no ITK.
#include "internal/inrimage.h"

#include <zlib.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <map>
#include <memory>
#include <sstream>

#include "xsect/common/errors.h"

namespace xsect::ingest::detail {

namespace {

[[noreturn]] void fail(const std::string& path, const std::string& problem, const std::string& hint = {}) {
  throw InputError(path, std::nullopt, "image", problem, hint);
}

std::string lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return std::tolower(c); });
  return s;
}

struct GzCloser {
  void operator()(gzFile_s* f) const { gzclose(f); }
};

/// Reads exactly n bytes; the count actually read.
std::size_t read_bytes(gzFile_s* f, unsigned char* out, std::size_t n) {
  std::size_t got = 0;
  while (got < n) {
    const unsigned chunk = unsigned(std::min<std::size_t>(n - got, 1u << 30));
    const int r = gzread(f, out + got, chunk);
    if (r <= 0) break;
    got += std::size_t(r);
  }
  return got;
}

long long header_int(const std::map<std::string, std::string>& h, const std::string& key, long long dflt,
                     const std::string& path) {
  const auto it = h.find(key);
  if (it == h.end()) return dflt;
  char* end = nullptr;
  const long long v = std::strtoll(it->second.c_str(), &end, 10);
  if (end == it->second.c_str() || *end != '\0')
    fail(path, "INRIMAGE header field " + key + "='" + it->second + "' is not an integer");
  return v;
}

double header_real(const std::map<std::string, std::string>& h, const std::string& key, double dflt,
                   const std::string& path) {
  const auto it = h.find(key);
  if (it == h.end()) return dflt;
  char* end = nullptr;
  const double v = std::strtod(it->second.c_str(), &end);
  if (end == it->second.c_str() || *end != '\0' || !std::isfinite(v))
    fail(path, "INRIMAGE header field " + key + "='" + it->second + "' is not a finite number");
  return v;
}

}  // namespace

bool is_inrimage_path(const std::string& path) {
  const std::string p = lower(path);
  for (const char* e : {".inr", ".inr.gz"}) {
    const std::size_t n = std::strlen(e);
    if (p.size() >= n && p.compare(p.size() - n, n, e) == 0) return true;
  }
  return false;
}

LabelVolume read_inrimage(const std::string& path) {
  std::unique_ptr<gzFile_s, GzCloser> f(gzopen(path.c_str(), "rb"));
  if (!f) fail(path, "cannot open for reading");

  // Header: 256-byte blocks until one holds the end mark "##}".
  std::string header;
  for (;;) {
    unsigned char block[256];
    const std::size_t got = read_bytes(f.get(), block, sizeof block);
    if (got != sizeof block)
      fail(path, header.empty() ? "not an INRIMAGE file (shorter than its 256-byte header)"
                                : "truncated INRIMAGE header (no '##}' end mark)");
    header.append(reinterpret_cast<const char*>(block), sizeof block);
    if (header.size() == 256 && header.compare(0, 12, "#INRIMAGE-4#") != 0)
      fail(path, "not an INRIMAGE-4 file (it does not start with '#INRIMAGE-4#{')");
    if (header.find("##}") != std::string::npos) break;
    if (header.size() > (1u << 20)) fail(path, "INRIMAGE header longer than 1 MB (no '##}' end mark)");
  }
  std::map<std::string, std::string> h;
  std::istringstream lines(header.substr(0, header.find("##}")));
  std::string line;
  while (std::getline(lines, line)) {
    const auto eq = line.find('=');
    if (line.empty() || line[0] == '#' || eq == std::string::npos) continue;
    std::string value = line.substr(eq + 1);
    while (!value.empty() && std::isspace(static_cast<unsigned char>(value.back()))) value.pop_back();
    h[line.substr(0, eq)] = value;
  }

  LabelVolume v;
  const char* dims[3] = {"XDIM", "YDIM", "ZDIM"};
  for (int d = 0; d < 3; ++d) {
    if (!h.count(dims[d])) fail(path, std::string("INRIMAGE header has no ") + dims[d]);
    const long long n = header_int(h, dims[d], 0, path);
    if (n < 1 || n > std::numeric_limits<int>::max())
      fail(path, std::string("INRIMAGE ") + dims[d] + " = " + std::to_string(n) + " out of range");
    v.size[d] = int(n);
  }
  const long long vdim = header_int(h, "VDIM", 1, path);
  if (vdim != 1)
    fail(path, "image has " + std::to_string(vdim) + " components per voxel (VDIM); a label image has one",
         "save the labels as a grey image");
  const char* sp[3] = {"VX", "VY", "VZ"};
  const char* tr[3] = {"TX", "TY", "TZ"};
  double origin[3];
  for (int d = 0; d < 3; ++d) {
    v.spacing[d] = header_real(h, sp[d], 1.0, path);
    if (!(v.spacing[d] > 0)) fail(path, std::string("INRIMAGE voxel size ") + sp[d] + " must be > 0");
    origin[d] = header_real(h, tr[d], 0.0, path);
  }
  v.origin = {origin[0], origin[1], origin[2]};
  for (const char* r : {"RX", "RY", "RZ"})
    if (header_real(h, r, 0.0, path) != 0)
      fail(path, std::string("rotated INRIMAGE (") + r + " = " + h[r] + ") is not supported",
           "convert it to NRRD or NIfTI with its direction");

  const std::string type = h.count("TYPE") ? h["TYPE"] : "";
  const std::string pixsize = h.count("PIXSIZE") ? h["PIXSIZE"] : "";
  int bits = 0;
  if (std::sscanf(pixsize.c_str(), "%d bits", &bits) != 1)
    fail(path, "INRIMAGE header field PIXSIZE='" + pixsize + "' is not 'N bits'");
  const bool is_float = type == "float";
  const bool is_signed = type == "signed fixed";
  if (!is_float && !is_signed && type != "unsigned fixed")
    fail(path, "INRIMAGE TYPE='" + type + "' is not supported", "expected unsigned fixed, signed fixed or float");
  if (is_float ? (bits != 32 && bits != 64) : (bits != 8 && bits != 16 && bits != 32))
    fail(path, "INRIMAGE PIXSIZE=" + pixsize + " is not supported for TYPE=" + type);
  const std::string cpu = h.count("CPU") ? lower(h["CPU"]) : "decm";
  bool little;
  if (cpu == "decm" || cpu == "alpha" || cpu == "pc") little = true;
  else if (cpu == "sun" || cpu == "sgi") little = false;
  else fail(path, "INRIMAGE CPU='" + cpu + "' is not known", "expected decm, alpha, pc, sun or sgi");

  const std::size_t n = std::size_t(v.size[0]) * std::size_t(v.size[1]) * std::size_t(v.size[2]);
  const std::size_t bytes = std::size_t(bits / 8);
  std::vector<unsigned char> raw(n * bytes);
  const std::size_t got = read_bytes(f.get(), raw.data(), raw.size());
  if (got != raw.size())
    fail(path, "truncated INRIMAGE data: " + std::to_string(got) + " of " + std::to_string(raw.size()) +
                   " bytes (" + std::to_string(v.size[0]) + " x " + std::to_string(v.size[1]) + " x " +
                   std::to_string(v.size[2]) + " voxels of " + std::to_string(bits) + " bits)");
  const std::uint16_t one = 1;
  unsigned char first_byte;
  std::memcpy(&first_byte, &one, 1);
  const bool swap = bytes > 1 && (first_byte == 1) != little;

  v.values.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    unsigned char b[8];
    std::memcpy(b, raw.data() + i * bytes, bytes);
    if (swap) std::reverse(b, b + bytes);
    double x;
    if (is_float) {
      if (bits == 32) {
        float fl;
        std::memcpy(&fl, b, 4);
        x = fl;
      } else {
        std::memcpy(&x, b, 8);
      }
    } else if (bits == 8) {
      x = is_signed ? double(std::int8_t(b[0])) : double(b[0]);
    } else if (bits == 16) {
      std::uint16_t u;
      std::memcpy(&u, b, 2);
      x = is_signed ? double(std::int16_t(u)) : double(u);
    } else {
      std::uint32_t u;
      std::memcpy(&u, b, 4);
      x = is_signed ? double(std::int32_t(u)) : double(u);
    }
    if (!(x == std::floor(x)) || x < double(std::numeric_limits<std::int32_t>::min()) ||
        x > double(std::numeric_limits<std::int32_t>::max())) {
      const std::size_t i0 = i % std::size_t(v.size[0]);
      const std::size_t i1 = (i / std::size_t(v.size[0])) % std::size_t(v.size[1]);
      const std::size_t i2 = i / (std::size_t(v.size[0]) * std::size_t(v.size[1]));
      fail(path, "voxel (" + std::to_string(i0) + ", " + std::to_string(i1) + ", " + std::to_string(i2) +
                     ") holds " + std::to_string(x) + ", not an integer label in the int32 range",
           "labels must be integers");
    }
    v.values[i] = std::int32_t(x);
  }
  v.file_dimension = v.size[2] > 1 ? 3 : 2;
  v.has_header_geometry = true;
  return v;
}

}  // namespace xsect::ingest::detail
