// CSL reader (header CSLC), the contour-set format of the CrossSections tools.
//
// Semantics pinned down on the 12 files in /work/shared/data/contours_csl (docs/sections.md):
//   CSLC
//   n_planes n_labels                 n_labels counts background too (an upper bound)
//   index n_vertices n_components A B C D     per plane; index 1-based, A x+B y+C z+D = 0,
//                                             (A, B, C) not unit
//   x y z                              n_vertices lines
//   n[hP] label i0 i1 ... i(n-1)       per component: a ring of 0-based vertex indices;
//                                      "hP" marks a hole of component P (0-based, in this
//                                      plane). Labels of solid components start at 1.
// A hole's own label field is not a material: in balloondog and Horsers a hole says 2
// inside a label-1 component, and no label-2 region exists anywhere (balloondog is one
// solid). Holes are therefore cut from their parent; a differing hole label is noted.
#include <cmath>
#include <map>
#include <set>

#include "internal/plane_frame.h"
#include "xsect/common/errors.h"
#include "xsect/sections/io.h"

namespace xsect::sections {

SectionSet read_csl(const std::string& path, ReadNotes* notes) {
  internal::Tokens tk(path);
  const std::string magic = tk.next("header CSLC");
  if (magic != "CSLC") tk.fail("missing header 'CSLC' (got '" + magic + "')", {}, "not a CSL file");
  const auto n_planes = tk.next_int("number of planes", 1, 1000000);
  const auto n_labels = tk.next_int("number of labels", 0, 1000000000);
  SectionSet out;
  std::set<Label> used;
  std::set<std::string> ids;
  double worst_dev = 0;
  std::string worst_plane;
  std::size_t hole_label_mismatch = 0, label_over_header = 0;
  for (long long p = 0; p < n_planes; ++p) {
    const auto index = tk.next_int("plane index", -1000000000, 1000000000);
    const std::string sid = "plane" + std::to_string(index);
    if (!ids.insert(sid).second) tk.fail("duplicate plane index " + std::to_string(index));
    const auto nv = tk.next_int("number of vertices", 0, 100000000);
    const auto nc = tk.next_int("number of components", 0, 100000000);
    const double A = tk.next_double("plane A"), B = tk.next_double("plane B"),
                 C = tk.next_double("plane C"), D = tk.next_double("plane D");
    const Vector3 N{A, B, C};
    const double nn = dot(N, N);
    if (!(nn > 0) || !std::isfinite(nn))
      tk.fail("plane normal (A, B, C) = (0, 0, 0) or too large", sid);
    std::vector<Point3> verts(static_cast<std::size_t>(nv));
    Point3 centroid{0, 0, 0};
    for (auto& v : verts) {
      v.x = tk.next_double("vertex x");
      v.y = tk.next_double("vertex y");
      v.z = tk.next_double("vertex z");
      centroid = centroid + v;
    }
    Section sec;
    sec.id = sid;
    const auto fr = internal::canonical_frame(N);
    sec.u = fr.u;
    sec.v = fr.v;
    // Origin: the vertex centroid (or the world origin) projected onto the plane.
    const Point3 c = nv > 0 ? (1.0 / static_cast<double>(nv)) * centroid : Point3{0, 0, 0};
    sec.origin = c - ((dot(N, c) + D) / nn) * N;
    const double inv_len = 1.0 / std::sqrt(nn);
    std::vector<Point2> uv(verts.size());
    for (std::size_t i = 0; i < verts.size(); ++i) {
      const double dev = std::fabs(dot(N, verts[i]) + D) * inv_len;
      if (dev > worst_dev) {
        worst_dev = dev;
        worst_plane = sid;
      }
      uv[i] = sec.to_plane(verts[i]);
    }
    // Components: solids become regions, holes go to their parent afterwards.
    struct Comp {
      Ring2 ring;
      Label label;
      long long parent;  // -1: solid
      std::size_t line;
    };
    std::vector<Comp> comps;
    for (long long k = 0; k < nc; ++k) {
      const std::string head = tk.next("component vertex count");
      const std::size_t line = tk.line();
      const auto h = head.find('h');
      const auto n = tk.to_int(head.substr(0, h), "component vertex count", 0, nv);
      long long parent = -1;
      if (h != std::string::npos) parent = tk.to_int(head.substr(h + 1), "hole parent", 0, nc - 1);
      const auto label = tk.next_int("component label", 0, 2147483647);
      Comp cp{{}, static_cast<Label>(label), parent, line};
      cp.ring.reserve(static_cast<std::size_t>(n));
      for (long long i = 0; i < n; ++i)
        cp.ring.push_back(uv[static_cast<std::size_t>(tk.next_int("vertex index", 0, nv - 1))]);
      comps.push_back(std::move(cp));
    }
    std::vector<int> region_of(comps.size(), -1);
    for (std::size_t k = 0; k < comps.size(); ++k) {
      if (comps[k].parent >= 0) continue;
      region_of[k] = static_cast<int>(sec.regions.size());
      sec.regions.push_back({comps[k].label, {comps[k].ring, {}}});
      if (comps[k].label != 0) used.insert(comps[k].label);
      if (comps[k].label >= n_labels) ++label_over_header;
    }
    for (std::size_t k = 0; k < comps.size(); ++k) {
      const Comp& cp = comps[k];
      if (cp.parent < 0) continue;
      const int r = region_of[static_cast<std::size_t>(cp.parent)];
      if (r < 0)
        throw InputError(path, sid, "line " + std::to_string(cp.line),
                         "hole of component " + std::to_string(cp.parent) + ", which is itself a hole");
      if (cp.label != comps[static_cast<std::size_t>(cp.parent)].label) ++hole_label_mismatch;
      sec.regions[static_cast<std::size_t>(r)].shape.holes.push_back(cp.ring);
    }
    out.sections.push_back(std::move(sec));
  }
  if (!tk.at_end()) tk.fail("unexpected data after the last plane", {}, "wrong plane count?");
  std::size_t i = 0;
  for (Label l : used) out.labels.push_back({l, "label " + std::to_string(l), internal::label_color(i++)});
  if (notes) {
    if (worst_dev > 0) {  // vertices exactly on their planes: nothing moved, nothing to say
      char buf[160];
      std::snprintf(buf, sizeof buf, "%s: projected vertices onto their planes; largest deviation %.3g mm (%s)",
                    path.c_str(), worst_dev, worst_plane.c_str());
      notes->messages.push_back(buf);
    }
    if (hole_label_mismatch)
      notes->messages.push_back(path + ": " + std::to_string(hole_label_mismatch) +
                                " hole(s) carry a label different from their parent; holes are cut "
                                "from the parent (label 0 inside)");
    if (label_over_header)
      notes->messages.push_back(path + ": " + std::to_string(label_over_header) +
                                " component(s) use a label >= the header's label count " +
                                std::to_string(n_labels));
  }
  return out;
}

}  // namespace xsect::sections
