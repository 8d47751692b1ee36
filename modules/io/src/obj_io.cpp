// xsect::io Wavefront OBJ: `v x y z` and triangular `f` lines.
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>

#include "mesh_formats.h"

namespace xsect::io::detail {

void write_obj(const LabelSurface& s, const std::string& path) {
  std::ofstream out(path, std::ios::trunc);
  if (!out) fail(path, "", "cannot write");
  out << "# xsect label surface\n# label " << s.label << "\n";
  char buf[96];
  for (const Point3& p : s.vertices) {
    // %.17g round-trips every double exactly.
    std::snprintf(buf, sizeof buf, "v %.17g %.17g %.17g\n", p.x, p.y, p.z);
    out << buf;
  }
  for (const auto& t : s.triangles) out << "f " << t[0] + 1 << ' ' << t[1] + 1 << ' ' << t[2] + 1 << '\n';
  if (!out) fail(path, "", "cannot write (disk full?)");
}

LabelSurface read_obj(const std::string& path) {
  std::ifstream in(path);
  if (!in) fail(path, "", "cannot open for reading");
  LabelSurface s;
  std::string line;
  std::size_t lineno = 0;
  bool saw_label = false;
  while (std::getline(in, line)) {
    ++lineno;
    const std::string where = "line " + std::to_string(lineno);
    std::istringstream ls(line);
    std::string tag;
    if (!(ls >> tag)) continue;
    if (tag == "#") {
      std::string key;
      long long l;
      if (!saw_label && ls >> key && key == "label" && ls >> l) {
        s.label = static_cast<meshing::Label>(l);
        saw_label = true;
      }
    } else if (tag == "v") {
      std::string c[3];
      if (!(ls >> c[0] >> c[1] >> c[2])) fail(path, where, "vertex needs 3 coordinates");
      double x[3];
      for (int k = 0; k < 3; ++k) {
        char* end = nullptr;
        x[k] = std::strtod(c[k].c_str(), &end);
        if (end == c[k].c_str() || *end != '\0') fail(path, where, "unparsable coordinate '" + c[k] + "'");
      }
      s.vertices.push_back({x[0], x[1], x[2]});
    } else if (tag == "f") {
      std::vector<std::int32_t> idx;
      std::string tok;
      while (ls >> tok) {
        // "i", "i/t", "i//n", "i/t/n"; negative = relative to the end.
        char* end = nullptr;
        const long long i = std::strtoll(tok.c_str(), &end, 10);
        if (end == tok.c_str() || (*end != '\0' && *end != '/') || i == 0)
          fail(path, where, "bad face index '" + tok + "'");
        const long long n = static_cast<long long>(s.vertices.size());
        const long long zero_based = i > 0 ? i - 1 : n + i;
        if (zero_based < 0 || zero_based >= n)
          fail(path, where, "face index " + tok + " refers to no vertex defined so far");
        idx.push_back(static_cast<std::int32_t>(zero_based));
      }
      if (idx.size() != 3)
        fail(path, where, "non-triangle face with " + std::to_string(idx.size()) + " vertices",
             "only triangles are accepted");
      s.triangles.push_back({idx[0], idx[1], idx[2]});
    } else if (tag == "l" || tag == "p") {
      fail(path, where, "line or point element", "only triangles are accepted");
    }
    // vt, vn, g, o, s, usemtl, mtllib: ignored.
  }
  check_surface(s, path);
  return s;
}

}  // namespace xsect::io::detail
