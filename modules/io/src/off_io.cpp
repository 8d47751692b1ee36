// xsect::io Object File Format (OFF), read only: the format of CGAL's and Geomview's sample
// meshes (the femur, knot and eight of the shared data). ASCII `OFF` with triangular faces.
#include <array>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <vector>

#include "mesh_formats.h"

namespace xsect::io::detail {

namespace {

/// Whitespace-separated tokens of the file with their line numbers; `#` starts a comment
/// that runs to the end of its line.
struct OffTokens {
  std::vector<std::string> tok;
  std::vector<std::size_t> line;
};

OffTokens tokenize(std::istream& in) {
  OffTokens t;
  std::string s;
  std::size_t lineno = 0;
  while (std::getline(in, s)) {
    ++lineno;
    const auto hash = s.find('#');
    if (hash != std::string::npos) s.resize(hash);
    std::istringstream ls(s);
    std::string w;
    while (ls >> w) {
      t.tok.push_back(w);
      t.line.push_back(lineno);
    }
  }
  return t;
}

}  // namespace

LabelSurface read_off(const std::string& path) {
  std::ifstream in(path);
  if (!in) fail(path, "", "cannot open for reading");
  const OffTokens t = tokenize(in);
  std::size_t k = 0;
  auto where = [&](std::size_t i) {
    return i < t.line.size() ? "line " + std::to_string(t.line[i]) : std::string("end of file");
  };
  auto need = [&](const std::string& what) -> const std::string& {
    if (k >= t.tok.size()) fail(path, "end of file", "truncated: expected " + what);
    return t.tok[k++];
  };
  auto integer = [&](const std::string& what) {
    const std::size_t at = k;
    const std::string& w = need(what);
    char* end = nullptr;
    const long long v = std::strtoll(w.c_str(), &end, 10);
    if (end == w.c_str() || *end != '\0' || v < 0)
      fail(path, where(at), "expected " + what + " (a non-negative integer), got '" + w + "'");
    return v;
  };
  auto real = [&](const std::string& what) {
    const std::size_t at = k;
    const std::string& w = need(what);
    char* end = nullptr;
    const double v = std::strtod(w.c_str(), &end);
    if (end == w.c_str() || *end != '\0') fail(path, where(at), "unparsable " + what + " '" + w + "'");
    return v;
  };

  if (t.tok.empty()) fail(path, "", "empty file", "expected an OFF header");
  const std::string& magic = t.tok[k++];
  if (magic != "OFF") {
    if (magic.size() > 3 && magic.compare(magic.size() - 3, 3, "OFF") == 0)
      fail(path, "line " + std::to_string(t.line[0]), "OFF variant '" + magic + "' is not supported",
           "only plain OFF (x y z per vertex) is read");
    fail(path, "line " + std::to_string(t.line[0]), "not an OFF file (header '" + magic + "')");
  }
  const long long nv = integer("vertex count");
  const long long nf = integer("face count");
  integer("edge count");
  constexpr long long kMax = 1LL << 31;
  if (nv >= kMax || nf >= kMax) fail(path, where(k - 1), "too many vertices or faces");

  LabelSurface s;
  s.vertices.reserve(static_cast<std::size_t>(nv));
  for (long long i = 0; i < nv; ++i) {
    const std::size_t at = k;
    const double x = real("x coordinate"), y = real("y coordinate"), z = real("z coordinate");
    // Anything after x y z on the vertex's line (a colour, a normal) belongs to OFF variants.
    if (k < t.tok.size() && t.line[k] == t.line[at])
      fail(path, where(k), "vertex " + std::to_string(i) + " has more than 3 numbers",
           "only plain OFF (x y z per vertex) is read");
    s.vertices.push_back({x, y, z});
  }
  s.triangles.reserve(static_cast<std::size_t>(nf));
  for (long long f = 0; f < nf; ++f) {
    const std::size_t at = k;
    const long long n = integer("face vertex count");
    if (n != 3)
      fail(path, where(at), "non-triangle face with " + std::to_string(n) + " vertices",
           "only triangles are accepted");
    std::array<std::int32_t, 3> tri{};
    for (int j = 0; j < 3; ++j) {
      const long long v = integer("face vertex index");
      if (v >= nv)
        fail(path, where(k - 1), "face " + std::to_string(f) + ": vertex index " + std::to_string(v) +
                                     " out of range (" + std::to_string(nv) + " vertices)");
      tri[j] = static_cast<std::int32_t>(v);
    }
    // A face colour may follow on the same line: skip it.
    while (k < t.tok.size() && t.line[k] == t.line[at]) ++k;
    s.triangles.push_back(tri);
  }
  if (k < t.tok.size())
    fail(path, where(k), "unexpected data after the " + std::to_string(nf) + " faces");
  check_surface(s, path);
  return s;
}

}  // namespace xsect::io::detail
