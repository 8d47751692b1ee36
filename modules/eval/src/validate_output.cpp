// xsect::eval output validation: exact geometry (CGAL Epeck) and the public entry points.
// Degenerate triangles and intersecting pairs come from meshing::find_soup_defects (the same
// exact predicates the core's rounding repair uses).
#include "xsect/eval/validate_output.h"

#include <CGAL/Exact_predicates_exact_constructions_kernel.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>
#include <regex>
#include <tuple>

#include "validate_internal.h"
#include "xsect/common/errors.h"
#include "xsect/io/mesh_io.h"
#include "xsect/meshing/soup_defects.h"
#include "xsect/sections/io.h"
#include "xsect/sections/validate.h"

namespace xsect::eval {

namespace {

using K = CGAL::Epeck;
using meshing::InterfaceMesh;
using meshing::Label;
using meshing::LabelSurface;
using meshing::Tri;
using detail::IssueSink;

/// Generalised winding number of q w.r.t. the triangles of `s` in component != skip.
double winding_number(const LabelSurface& s, const std::vector<std::size_t>& comp, std::size_t skip,
                      const Point3& q) {
  double total = 0;
  for (std::size_t i = 0; i < s.triangles.size(); ++i) {
    if (comp[i] == skip) continue;
    const Point3 a = s.vertices[s.triangles[i][0]] - q, b = s.vertices[s.triangles[i][1]] - q,
                 c = s.vertices[s.triangles[i][2]] - q;
    const double la = norm(a), lb = norm(b), lc = norm(c);
    const double num = dot(a, cross(b, c));
    const double den = la * lb * lc + dot(a, b) * lc + dot(a, c) * lb + dot(b, c) * la;
    total += 2 * std::atan2(num, den);
  }
  return total / (4 * M_PI);
}

/// Volume check of a closed, oriented surface: the total enclosed volume is positive, and
/// every component of negative volume is a cavity wall inside another component (generalised
/// winding number of a point on it, in doubles, >= 1/2). Zero-volume (flat) components are
/// left to the degenerate and intersection checks.
void check_volume(const LabelSurface& s, const std::string& where, IssueSink& sink) {
  std::vector<std::size_t> comp;
  const std::size_t nc = detail::triangle_components(s.triangles, comp);
  std::vector<K::FT> vol6(nc, K::FT(0));
  K::FT total(0);
  auto vec = [&](std::int32_t i) {
    const Point3& p = s.vertices[std::size_t(i)];
    return K::Vector_3(p.x, p.y, p.z);
  };
  for (std::size_t i = 0; i < s.triangles.size(); ++i) {
    const Tri& t = s.triangles[i];
    const K::FT v = CGAL::determinant(vec(t[0]), vec(t[1]), vec(t[2]));
    vol6[comp[i]] += v;
    total += v;
  }
  if (CGAL::sign(total) != CGAL::POSITIVE) {
    sink.add("volume", where, where,
             std::string("enclosed volume is ") + (CGAL::sign(total) == CGAL::ZERO ? "zero" : "negative") +
                 " (" + std::to_string(CGAL::to_double(total) / 6) + " mm^3): surface inverted or empty");
    return;
  }
  for (std::size_t c = 0; c < nc; ++c) {
    if (CGAL::sign(vol6[c]) != CGAL::NEGATIVE) continue;  // zero: flat, see degenerate / intersections
    std::size_t t = 0;
    while (comp[t] != c) ++t;
    const Tri& tri = s.triangles[t];
    const Point3 q = (1.0 / 3.0) * (s.vertices[tri[0]] + s.vertices[tri[1]] + s.vertices[tri[2]]);
    if (winding_number(s, comp, c, q) < 0.5)
      sink.add("volume", where, where,
               "component " + std::to_string(c) + " has negative volume (" +
                   std::to_string(CGAL::to_double(vol6[c]) / 6) +
                   " mm^3) and is not a cavity inside another component (inverted)");
  }
}

std::string labels_of(const InterfaceMesh& m, std::size_t t) {
  return std::to_string(m.label_back[t]) + "|" + std::to_string(m.label_front[t]);
}

void check_surface(const LabelSurface& s, const std::string& where, IssueSink& sink) {
  const bool closed = detail::check_closed_oriented(s, where, sink);
  const meshing::SoupDefects d = meshing::find_soup_defects(s.vertices, s.triangles);
  for (std::size_t i = 0; i < s.triangles.size(); ++i)
    if (d.degenerate[i])
      sink.add("degenerate", where, where, "triangle " + std::to_string(i) + " has zero area");
  for (const auto& [i, j] : d.intersecting)
    sink.add("self_intersection", where, where,
             "triangles " + std::to_string(i) + " and " + std::to_string(j) + " intersect");
  if (closed) check_volume(s, where, sink);
}

}  // namespace

ValidationResult validate_label_surface(const LabelSurface& s) {
  ValidationResult r;
  {
    IssueSink sink(r.issues);
    for (std::size_t t = 0; t < s.triangles.size(); ++t)
      for (std::int32_t v : s.triangles[t])
        if (v < 0 || static_cast<std::size_t>(v) >= s.vertices.size()) {
          sink.add("mesh", "label", "label " + std::to_string(s.label),
                   "triangle " + std::to_string(t) + " has vertex index " + std::to_string(v) + " out of range");
          return r;
        }
    check_surface(s, "label " + std::to_string(s.label), sink);
  }
  return r;
}

ValidationResult validate_interface_mesh(const InterfaceMesh& m, const sections::SectionSet* secs) {
  ValidationResult r;
  IssueSink sink(r.issues);
  const std::size_t nt = m.triangles.size();
  if (m.label_front.size() != nt || m.label_back.size() != nt || (!m.owner.empty() && m.owner.size() != nt)) {
    sink.add("labels", "mesh", "interface mesh", "label arrays do not have one entry per triangle");
    sink.flush();
    return r;
  }
  for (std::size_t t = 0; t < nt; ++t)
    for (std::int32_t v : m.triangles[t])
      if (v < 0 || static_cast<std::size_t>(v) >= m.vertices.size()) {
        sink.add("mesh", "mesh", "triangle " + std::to_string(t),
                 "vertex index " + std::to_string(v) + " out of range");
        sink.flush();
        return r;
      }
  for (std::size_t t = 0; t < nt; ++t)
    if (m.label_front[t] == m.label_back[t])
      sink.add("labels", "mesh", "triangle " + std::to_string(t),
               "label " + std::to_string(m.label_front[t]) + " on both sides");

  // Geometry on the whole interface mesh: degenerate triangles and intersecting pairs. A
  // pair bordering a common label L (other than 0) is a self-intersection of L's surface;
  // any other pair is an overlap between labels.
  const meshing::SoupDefects defects = meshing::find_soup_defects(m.vertices, m.triangles);
  for (std::size_t t = 0; t < nt; ++t)
    if (defects.degenerate[t])
      sink.add("degenerate", "mesh", "triangle " + std::to_string(t) + " (labels " + labels_of(m, t) + ")",
               "zero-area triangle");
  for (const auto& [i, j] : defects.intersecting) {
    Label common = 0;
    for (Label a : {m.label_back[i], m.label_front[i]})
      if (a != 0 && (a == m.label_back[j] || a == m.label_front[j])) common = a;
    const std::string tris = "triangles " + std::to_string(i) + " (labels " + labels_of(m, i) + ") and " +
                             std::to_string(j) + " (labels " + labels_of(m, j) + ")";
    if (common != 0)
      sink.add("self_intersection", "label " + std::to_string(common), "label " + std::to_string(common),
               tris + " intersect");
    else
      sink.add("overlap", "mesh", tris, "intersect other than in a shared vertex or edge");
  }

  // Per label: closed, oriented, volume (intersections were covered above).
  for (Label l : meshing::labels_in(m)) {
    const LabelSurface s = meshing::extract_label_surface(m, l);
    const std::string where = "label " + std::to_string(l);
    if (detail::check_closed_oriented(s, where, sink)) check_volume(s, where, sink);
  }
  if (secs) detail::check_interpolation(m, *secs, sink);
  sink.flush();
  return r;
}

namespace {

/// True when `a` and `b` have the same oriented triangles (as coordinate triples, any
/// cyclic rotation, any order). With `float32`, `b`'s coordinates are first rounded to
/// float, the precision of binary STL.
bool same_triangles(const LabelSurface& a, const LabelSurface& b, bool float32) {
  if (a.triangles.size() != b.triangles.size()) return false;
  using Key = std::array<double, 9>;
  auto keys = [](const LabelSurface& s, bool round) {
    std::vector<Key> k;
    k.reserve(s.triangles.size());
    for (const auto& t : s.triangles) {
      std::array<std::array<double, 3>, 3> p;
      for (int i = 0; i < 3; ++i) {
        const Point3& v = s.vertices[t[i]];
        p[i] = {v.x, v.y, v.z};
        if (round)
          for (double& c : p[i]) c = static_cast<double>(static_cast<float>(c));
      }
      const int first = static_cast<int>(std::min_element(p.begin(), p.end()) - p.begin());
      Key key;
      for (int i = 0; i < 3; ++i)
        for (int c = 0; c < 3; ++c) key[3 * i + c] = p[(first + i) % 3][c];
      k.push_back(key);
    }
    std::sort(k.begin(), k.end());
    return k;
  };
  return keys(a, false) == keys(b, float32);
}

}  // namespace

ValidationResult validate_output_dir(const std::string& outdir, const std::string& sections_path) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (!fs::is_directory(outdir, ec))
    throw InputError(outdir, std::nullopt, "", "no such output folder");
  const InterfaceMesh m = io::read_interface_vtp((fs::path(outdir) / "interfaces.vtp").string());
  std::optional<sections::SectionSet> secs;
  if (!sections_path.empty()) {
    secs = sections::read_sections_any(sections_path);
    sections::validate_sections(*secs, sections_path);
  }
  ValidationResult r = validate_interface_mesh(m, secs ? &*secs : nullptr);

  // Per-label files: each must be a valid surface of a label in the mesh with as many
  // triangles as the interface mesh gives that label; each label needs at least one file.
  static const std::regex name_re(R"(label_(-?[0-9]+)\.(stl|ply|obj|vtp))", std::regex::icase);
  std::vector<fs::path> files;
  for (const auto& e : fs::directory_iterator(outdir, ec))
    if (e.is_regular_file() && std::regex_match(e.path().filename().string(), name_re)) files.push_back(e.path());
  std::sort(files.begin(), files.end());
  const std::vector<Label> present = meshing::labels_in(m);
  std::map<Label, std::size_t> expected;
  std::map<Label, LabelSurface> derived;
  for (Label l : present) {
    derived[l] = meshing::extract_label_surface(m, l);
    expected[l] = derived[l].triangles.size();
  }
  std::map<Label, int> seen;
  IssueSink sink(r.issues);
  for (const fs::path& f : files) {
    std::smatch mt;
    const std::string name = f.filename().string();
    std::regex_match(name, mt, name_re);
    const Label l = static_cast<Label>(std::stol(mt[1].str()));
    const std::string where = "file " + name;
    if (!expected.count(l)) {
      sink.add("files", where, where, "label " + std::to_string(l) + " does not occur in interfaces.vtp");
      continue;
    }
    ++seen[l];
    LabelSurface s = io::read_label_surface(f.string());
    s.label = l;
    if (s.triangles.size() != expected[l])
      sink.add("files", where, where,
               std::to_string(s.triangles.size()) + " triangles, but interfaces.vtp gives label " +
                   std::to_string(l) + " " + std::to_string(expected[l]));
    // A file that is exactly the surface derived from interfaces.vtp (for STL: exactly its
    // float32 rounding, the format's precision) was validated geometrically above, on the
    // double coordinates; it only needs its own closedness/orientation check (topology
    // after the reader's welding). Any other file gets every check on its own coordinates.
    std::string ext = mt[2].str();
    std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
    const bool float32 = ext == "stl";
    if (same_triangles(s, derived.at(l), float32)) {
      detail::check_closed_oriented(s, where + ": label " + std::to_string(l), sink);
      continue;
    }
    sink.add("files", where, where,
             std::string("triangles differ from the label's surface in interfaces.vtp") +
                 (float32 ? " (compared at float32 precision)" : ""));
    const ValidationResult fr = validate_label_surface(s);
    for (ValidationIssue i : fr.issues) {
      i.where = where + ": " + i.where;
      r.issues.push_back(i);
    }
  }
  for (Label l : present)
    if (!seen.count(l))
      sink.add("files", "files", "label " + std::to_string(l), "no label_" + std::to_string(l) + ".<ext> file");
  sink.flush();
  return r;
}

}  // namespace xsect::eval
