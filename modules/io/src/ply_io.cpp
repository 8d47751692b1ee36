// xsect::io PLY: binary little-endian writer with per-face colour and label; reader for
// ascii, binary_little_endian and binary_big_endian files with any scalar types.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <iterator>
#include <sstream>

#include "mesh_formats.h"

namespace xsect::io::detail {

namespace {

enum class Scalar { i8, u8, i16, u16, i32, u32, f32, f64 };

bool parse_scalar(const std::string& n, Scalar& s) {
  if (n == "char" || n == "int8") s = Scalar::i8;
  else if (n == "uchar" || n == "uint8") s = Scalar::u8;
  else if (n == "short" || n == "int16") s = Scalar::i16;
  else if (n == "ushort" || n == "uint16") s = Scalar::u16;
  else if (n == "int" || n == "int32") s = Scalar::i32;
  else if (n == "uint" || n == "uint32") s = Scalar::u32;
  else if (n == "float" || n == "float32") s = Scalar::f32;
  else if (n == "double" || n == "float64") s = Scalar::f64;
  else return false;
  return true;
}

std::size_t size_of(Scalar s) {
  switch (s) {
    case Scalar::i8: case Scalar::u8: return 1;
    case Scalar::i16: case Scalar::u16: return 2;
    case Scalar::i32: case Scalar::u32: case Scalar::f32: return 4;
    case Scalar::f64: return 8;
  }
  return 0;
}

struct Property {
  std::string name;
  bool is_list = false;
  Scalar count_type = Scalar::u8, type = Scalar::f32;
};

struct Element {
  std::string name;
  std::size_t count = 0;
  std::vector<Property> props;
};

enum class Encoding { ascii, binary_le, binary_be };

/// Sequential value source over the body of a PLY file.
class Body {
 public:
  Body(const std::string& data, std::size_t pos, Encoding enc, const std::string& path)
      : data_(data), pos_(pos), enc_(enc), path_(path) {}

  double read(Scalar t) {
    if (enc_ == Encoding::ascii) return read_ascii();
    const std::size_t n = size_of(t);
    if (pos_ + n > data_.size()) fail(path_, "", "file truncated in the data section");
    unsigned char b[8];
    std::memcpy(b, data_.data() + pos_, n);
    pos_ += n;
    const bool file_le = enc_ == Encoding::binary_le;
    if (file_le != host_is_little_endian()) std::reverse(b, b + n);
    switch (t) {
      case Scalar::i8: { std::int8_t v; std::memcpy(&v, b, 1); return v; }
      case Scalar::u8: { std::uint8_t v; std::memcpy(&v, b, 1); return v; }
      case Scalar::i16: { std::int16_t v; std::memcpy(&v, b, 2); return v; }
      case Scalar::u16: { std::uint16_t v; std::memcpy(&v, b, 2); return v; }
      case Scalar::i32: { std::int32_t v; std::memcpy(&v, b, 4); return v; }
      case Scalar::u32: { std::uint32_t v; std::memcpy(&v, b, 4); return v; }
      case Scalar::f32: { float v; std::memcpy(&v, b, 4); return v; }
      case Scalar::f64: { double v; std::memcpy(&v, b, 8); return v; }
    }
    return 0;
  }

 private:
  double read_ascii() {
    while (pos_ < data_.size() && std::isspace(static_cast<unsigned char>(data_[pos_]))) ++pos_;
    if (pos_ >= data_.size()) fail(path_, "", "file truncated in the data section");
    const char* start = data_.c_str() + pos_;
    char* end = nullptr;
    const double v = std::strtod(start, &end);
    if (end == start) fail(path_, "", "unparsable number in the data section");
    pos_ += static_cast<std::size_t>(end - start);
    return v;
  }

  const std::string& data_;
  std::size_t pos_;
  Encoding enc_;
  const std::string& path_;
};

}  // namespace

void write_ply(const LabelSurface& s, const std::string& path, const std::array<double, 3>& rgb) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  if (!out) fail(path, "", "cannot write");
  out << "ply\nformat binary_little_endian 1.0\ncomment xsect label surface\n"
      << "comment label " << s.label << "\n"
      << "element vertex " << s.vertices.size() << "\n"
      << "property double x\nproperty double y\nproperty double z\n"
      << "element face " << s.triangles.size() << "\n"
      << "property list uchar int vertex_indices\n"
      << "property uchar red\nproperty uchar green\nproperty uchar blue\n"
      << "property int label\nend_header\n";
  for (const Point3& p : s.vertices) {
    put_le<double>(out, p.x);
    put_le<double>(out, p.y);
    put_le<double>(out, p.z);
  }
  const std::uint8_t r = to_byte(rgb[0]), g = to_byte(rgb[1]), b = to_byte(rgb[2]);
  for (const auto& t : s.triangles) {
    put_le<std::uint8_t>(out, 3);
    for (std::int32_t v : t) put_le<std::int32_t>(out, v);
    put_le<std::uint8_t>(out, r);
    put_le<std::uint8_t>(out, g);
    put_le<std::uint8_t>(out, b);
    put_le<std::int32_t>(out, s.label);
  }
  if (!out) fail(path, "", "cannot write (disk full?)");
}

LabelSurface read_ply(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) fail(path, "", "cannot open for reading");
  const std::string data((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (data.compare(0, 4, "ply\n") != 0 && data.compare(0, 5, "ply\r\n") != 0)
    fail(path, "", "not a PLY file (no 'ply' magic line)");
  const std::size_t hend = data.find("end_header");
  if (hend == std::string::npos) fail(path, "header", "no 'end_header'");
  std::size_t body = data.find('\n', hend);
  if (body == std::string::npos) fail(path, "header", "no data after 'end_header'");
  ++body;

  std::istringstream hs(data.substr(0, hend));
  std::string line;
  std::getline(hs, line);  // "ply"
  Encoding enc = Encoding::ascii;
  bool have_format = false;
  std::vector<Element> elems;
  LabelSurface s;
  while (std::getline(hs, line)) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    std::istringstream ls(line);
    std::string kw;
    if (!(ls >> kw)) continue;
    if (kw == "format") {
      std::string f;
      ls >> f;
      if (f == "ascii") enc = Encoding::ascii;
      else if (f == "binary_little_endian") enc = Encoding::binary_le;
      else if (f == "binary_big_endian") enc = Encoding::binary_be;
      else fail(path, "header", "unknown PLY format '" + f + "'");
      have_format = true;
    } else if (kw == "element") {
      Element e;
      long long n = -1;
      if (!(ls >> e.name >> n) || n < 0) fail(path, "header", "bad element line '" + line + "'");
      e.count = static_cast<std::size_t>(n);
      elems.push_back(e);
    } else if (kw == "property") {
      if (elems.empty()) fail(path, "header", "property before any element");
      Property p;
      std::string t;
      ls >> t;
      if (t == "list") {
        std::string ct, it;
        ls >> ct >> it >> p.name;
        p.is_list = true;
        if (!parse_scalar(ct, p.count_type) || !parse_scalar(it, p.type))
          fail(path, "header", "bad list property '" + line + "'");
      } else {
        ls >> p.name;
        if (!parse_scalar(t, p.type)) fail(path, "header", "unknown property type '" + t + "'");
      }
      elems.back().props.push_back(p);
    } else if (kw == "comment") {
      std::string key;
      long long l;
      if (ls >> key && key == "label" && ls >> l) s.label = static_cast<meshing::Label>(l);
    }
  }
  if (!have_format) fail(path, "header", "no 'format' line");

  Body b(data, body, enc, path);
  bool have_vertices = false, saw_face_label = false;
  for (const Element& e : elems) {
    const bool is_vertex = e.name == "vertex", is_face = e.name == "face";
    int ix = -1, iy = -1, iz = -1, ilist = -1, ilabel = -1;
    for (std::size_t k = 0; k < e.props.size(); ++k) {
      const std::string& n = e.props[k].name;
      if (n == "x") ix = static_cast<int>(k);
      if (n == "y") iy = static_cast<int>(k);
      if (n == "z") iz = static_cast<int>(k);
      if (e.props[k].is_list && (n == "vertex_indices" || n == "vertex_index")) ilist = static_cast<int>(k);
      if (n == "label" && !e.props[k].is_list) ilabel = static_cast<int>(k);
    }
    if (is_vertex && (ix < 0 || iy < 0 || iz < 0))
      fail(path, "vertex", "vertex element without x, y, z properties");
    if (is_face && ilist < 0) fail(path, "face", "face element without a vertex_indices list");
    if (is_vertex) { s.vertices.resize(e.count); have_vertices = true; }
    if (is_face) s.triangles.reserve(e.count);
    for (std::size_t i = 0; i < e.count; ++i) {
      Point3 p;
      std::vector<std::int32_t> idx;
      for (std::size_t k = 0; k < e.props.size(); ++k) {
        const Property& pr = e.props[k];
        if (pr.is_list) {
          const double cnt = b.read(pr.count_type);
          if (!(cnt >= 0) || cnt != std::floor(cnt)) fail(path, e.name, "bad list count");
          for (std::size_t j = 0; j < static_cast<std::size_t>(cnt); ++j) {
            const double v = b.read(pr.type);
            if (static_cast<int>(k) == ilist) {
              if (v != std::floor(v) || v < 0 || v > 2147483647.0)
                fail(path, "face[" + std::to_string(i) + "]", "bad vertex index");
              idx.push_back(static_cast<std::int32_t>(v));
            }
          }
        } else {
          const double v = b.read(pr.type);
          if (is_vertex) {
            if (static_cast<int>(k) == ix) p.x = v;
            if (static_cast<int>(k) == iy) p.y = v;
            if (static_cast<int>(k) == iz) p.z = v;
          } else if (is_face && static_cast<int>(k) == ilabel) {
            const auto l = static_cast<meshing::Label>(v);
            if (saw_face_label && l != s.label)
              fail(path, "face[" + std::to_string(i) + "].label",
                   "a label surface file holds one label, found " + std::to_string(s.label) +
                       " and " + std::to_string(l));
            s.label = l;
            saw_face_label = true;
          }
        }
      }
      if (is_vertex) s.vertices[i] = p;
      if (is_face) {
        if (idx.size() != 3)
          fail(path, "face[" + std::to_string(i) + "]",
               "non-triangle face with " + std::to_string(idx.size()) + " vertices",
               "only triangles are accepted");
        s.triangles.push_back({idx[0], idx[1], idx[2]});
      }
    }
  }
  if (!have_vertices) fail(path, "vertex", "no vertex element");
  check_surface(s, path);
  return s;
}

}  // namespace xsect::io::detail
