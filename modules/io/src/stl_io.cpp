// xsect::io STL: binary writer; binary and ASCII reader that welds equal points.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <iterator>
#include <cstring>
#include <fstream>
#include <map>
#include <sstream>
#include <tuple>

#include "mesh_formats.h"

namespace xsect::io::detail {

namespace {

/// Welds points with identical coordinates (exact double equality; -0 == +0). STL stores
/// every triangle corner separately, so this restores the shared vertices.
class Welder {
 public:
  explicit Welder(LabelSurface& s) : s_(s) {}
  std::int32_t id(const Point3& p) {
    const auto key = std::make_tuple(p.x, p.y, p.z);
    auto it = ids_.find(key);
    if (it != ids_.end()) return it->second;
    const auto i = static_cast<std::int32_t>(s_.vertices.size());
    s_.vertices.push_back(p);
    ids_.emplace(key, i);
    return i;
  }

 private:
  LabelSurface& s_;
  std::map<std::tuple<double, double, double>, std::int32_t> ids_;
};

void check_finite(const Point3& p, const std::string& path, std::size_t tri) {
  if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z))
    fail(path, "facet[" + std::to_string(tri) + "]", "non-finite coordinate");
}

LabelSurface read_stl_ascii(const std::string& text, const std::string& path) {
  LabelSurface s;
  Welder weld(s);
  std::istringstream in(text);
  std::string word;
  std::size_t facet = 0;
  std::vector<std::int32_t> corners;
  while (in >> word) {
    if (word == "vertex") {
      Point3 p;
      std::string xs, ys, zs;
      if (!(in >> xs >> ys >> zs))
        fail(path, "facet[" + std::to_string(facet) + "]", "truncated vertex line");
      try {
        p = {std::stod(xs), std::stod(ys), std::stod(zs)};
      } catch (const std::exception&) {
        fail(path, "facet[" + std::to_string(facet) + "]", "unparsable vertex coordinate");
      }
      check_finite(p, path, facet);
      corners.push_back(weld.id(p));
    } else if (word == "endfacet") {
      if (corners.size() != 3)
        fail(path, "facet[" + std::to_string(facet) + "]",
             "facet with " + std::to_string(corners.size()) + " vertices, expected 3");
      s.triangles.push_back({corners[0], corners[1], corners[2]});
      corners.clear();
      ++facet;
    }
  }
  if (!corners.empty()) fail(path, "facet[" + std::to_string(facet) + "]", "truncated facet");
  return s;
}

}  // namespace

void write_stl(const LabelSurface& s, const std::string& path) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  if (!out) fail(path, "", "cannot write");
  // The header must not start with "solid" (that marks ASCII STL to many readers).
  char header[80] = {};
  std::snprintf(header, sizeof header, "xsect binary STL, label %d", static_cast<int>(s.label));
  out.write(header, sizeof header);
  put_le<std::uint32_t>(out, static_cast<std::uint32_t>(s.triangles.size()));
  for (const auto& t : s.triangles) {
    const Point3& a = s.vertices[t[0]];
    const Point3& b = s.vertices[t[1]];
    const Point3& c = s.vertices[t[2]];
    Point3 n = cross(b - a, c - a);
    const double len = norm(n);
    if (len > 0) n = (1.0 / len) * n;
    for (const Point3& p : {n, a, b, c}) {
      put_le<float>(out, static_cast<float>(p.x));
      put_le<float>(out, static_cast<float>(p.y));
      put_le<float>(out, static_cast<float>(p.z));
    }
    put_le<std::uint16_t>(out, 0);
  }
  if (!out) fail(path, "", "cannot write (disk full?)");
}

LabelSurface read_stl(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) fail(path, "", "cannot open for reading");
  const std::string data((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const auto* bytes = reinterpret_cast<const unsigned char*>(data.data());
  if (data.size() >= 84) {
    const std::uint32_t n = get_le<std::uint32_t>(bytes + 80);
    if (data.size() == 84 + 50ull * n) {
      LabelSurface s;
      Welder weld(s);
      s.triangles.reserve(n);
      for (std::uint32_t t = 0; t < n; ++t) {
        const unsigned char* f = bytes + 84 + 50ull * t + 12;  // skip the normal
        std::array<std::int32_t, 3> tri{};
        for (int k = 0; k < 3; ++k) {
          const Point3 p{get_le<float>(f + 12 * k), get_le<float>(f + 12 * k + 4),
                         get_le<float>(f + 12 * k + 8)};
          check_finite(p, path, t);
          tri[k] = weld.id(p);
        }
        s.triangles.push_back(tri);
      }
      return s;
    }
  }
  if (data.compare(0, 5, "solid") == 0 && data.find("facet") != std::string::npos)
    return read_stl_ascii(data, path);
  if (data.compare(0, 5, "solid") == 0 && data.find("endsolid") != std::string::npos)
    return {};  // an empty ASCII solid
  fail(path, "", "not an STL file (neither binary of consistent size nor ASCII 'solid')");
}

}  // namespace xsect::io::detail
