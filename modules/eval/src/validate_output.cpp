// xsect::eval output validation: exact geometry (meshing predicates) and the public entry points.
// Degenerate triangles and intersecting pairs come from meshing::find_soup_defects (the same
// exact predicates the core's rounding repair uses).
#include "xsect/eval/validate_output.h"


#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>
#include <regex>
#include <tuple>

#include "validate_internal.h"
#include "xsect/common/errors.h"
#include "xsect/io/mesh_io.h"
#include "xsect/meshing/label_stats.h"
#include "xsect/meshing/soup_defects.h"
#include "xsect/meshing/triangle_components.h"
#include "xsect/meshing/volume_sign.h"
#include "xsect/meshing/winding.h"
#include "xsect/sections/io.h"
#include "xsect/sections/validate.h"

namespace xsect::eval {

namespace {

using meshing::InterfaceMesh;
using meshing::Label;
using meshing::LabelSurface;
using meshing::Tri;
using detail::IssueSink;

/// Total volume of a closed, oriented surface: positive (exact sign, meshing::volume_sign).
/// Returns whether it is.
bool check_total_volume(const LabelSurface& s, const std::string& where, IssueSink& sink) {
  const int sign = meshing::volume_sign(s.vertices, s.triangles);
  if (sign > 0) return true;
  const double approx = meshing::label_stats(s).volume_mm3;  // doubles, for the message only
  sink.add("volume", where, where,
           std::string("enclosed volume is ") + (sign == 0 ? "zero" : "negative") + " (" + std::to_string(approx) +
               " mm^3): surface inverted or empty");
  return false;
}

std::string labels_of(const InterfaceMesh& m, std::size_t t) {
  return std::to_string(m.label_back[t]) + "|" + std::to_string(m.label_front[t]);
}

/// The winding rule (meshing::winding_violations, docs/output.md "Volume and the winding
/// rule") as issues: within one label ("volume": a part nested inside another part of the
/// label, covered twice; a cavity wall inside no solid), between labels ("overlap": a
/// triangle inside a label it does not border, without any triangle intersecting).
/// \pre no degenerate or intersecting triangles; every label in `labels` has a closed,
/// oriented surface.
/// `where`: the issues' place for a label surface checked alone (default "label <id>").
void check_winding(const InterfaceMesh& m, const std::vector<Label>& labels, IssueSink& sink,
                   const std::string& where_alone = {}) {
  Label l = 0;  // the label of the current surface `s`, for the messages
  LabelSurface s;
  std::vector<std::int32_t> local;  // interface triangle -> index in s
  meshing::TriangleComponents comps;
  std::vector<double> vol;
  for (const meshing::WindingViolation& bad : meshing::winding_violations(m, labels)) {
    const std::size_t t = bad.triangle;
    const std::string where = where_alone.empty() ? "label " + std::to_string(bad.label) : where_alone;
    const std::string tri = "triangle " + std::to_string(t) + " (labels " + labels_of(m, t) + ")";
    if (bad.winding == meshing::kWindingUndecided) {  // excluded by the precondition
      sink.add("volume", where, where, "winding number at " + tri + " undecided (its centroid is on the surface)");
      continue;
    }
    if (m.label_back[t] != bad.label && m.label_front[t] != bad.label) {
      sink.add("overlap", "mesh", tri,
               "lies inside label " + std::to_string(bad.label) + " (winding number " + std::to_string(bad.winding) +
                   " of its surface there, not 0) without intersecting it: the labels overlap");
      continue;
    }
    if (comps.of.empty() || l != bad.label) {  // components and volumes of the label, for the message
      l = bad.label;
      s = meshing::extract_label_surface(m, l);
      local.assign(m.triangles.size(), -1);
      for (std::size_t u = 0, k = 0; u < m.triangles.size(); ++u)
        if ((m.label_back[u] == l) != (m.label_front[u] == l)) local[u] = static_cast<std::int32_t>(k++);
      comps = meshing::triangle_components(s.triangles);
      vol.assign(comps.count, 0.0);
      for (std::size_t i = 0; i < s.triangles.size(); ++i) {
        const Tri& u = s.triangles[i];
        vol[std::size_t(comps.of[i])] += dot(s.vertices[u[0]], cross(s.vertices[u[1]], s.vertices[u[2]])) / 6;
      }
    }
    // Windings on the two sides of t as a triangle of l's surface (normal out of l).
    const std::int64_t out = m.label_back[t] == l ? bad.winding : bad.winding - 1, in = out + 1;
    const std::size_t c = std::size_t(comps.of[std::size_t(local[t])]);
    const std::string comp = "component " + std::to_string(c);
    const std::string v = std::to_string(vol[c]) + " mm^3";
    if (out >= 1)
      sink.add("volume", where, where,
               comp + " (" + v + ") lies inside another part of the label: the label's winding number is " +
                   std::to_string(in) + " behind its " + tri + ", a region covered " + std::to_string(in) + " times");
    else if (out == -1 && vol[c] < 0)
      sink.add("volume", where, where,
               comp + " has negative volume (" + v +
                   ") and is not a cavity inside another component (inverted): the label's winding number is -1 "
                   "in front of its " + tri);
    else
      sink.add("volume", where, where,
               comp + " (" + v + "): the label's winding number is " + std::to_string(out) + " in front of its " +
                   tri + " and " + std::to_string(in) + " behind it, not 0 and 1 (inverted)");
  }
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
  if (!closed || !check_total_volume(s, where, sink)) return;
  // The winding rule needs a sample point on no other triangle: skipped when the surface has
  // degenerate or intersecting triangles (already reported).
  if (!d.intersecting.empty() || std::find(d.degenerate.begin(), d.degenerate.end(), 1) != d.degenerate.end())
    return;
  InterfaceMesh alone;  // the surface as an interface mesh: its label behind, 0 in front
  const Label l = s.label != 0 ? s.label : 1;
  alone.vertices = s.vertices;
  alone.triangles = s.triangles;
  alone.label_back.assign(s.triangles.size(), l);
  alone.label_front.assign(s.triangles.size(), 0);
  check_winding(alone, {l}, sink, where);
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

  // Per label: closed, oriented, total volume (intersections were covered above); then the
  // winding rule on the labels that pass, unless some triangles are degenerate or intersect
  // (already reported; a sample point could lie on another triangle).
  std::vector<Label> closed;
  for (Label l : meshing::labels_in(m)) {
    const LabelSurface s = meshing::extract_label_surface(m, l);
    const std::string where = "label " + std::to_string(l);
    if (detail::check_closed_oriented(s, where, sink) && check_total_volume(s, where, sink)) closed.push_back(l);
  }
  if (defects.intersecting.empty() &&
      std::find(defects.degenerate.begin(), defects.degenerate.end(), 1) == defects.degenerate.end())
    check_winding(m, closed, sink);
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
