// Label cells: diagram cells split by the owner's extended-image prisms (internal/label_cells.h).
#include <CGAL/Interval_nt.h>

#include <algorithm>

#include "internal/diagram_parallel.h"
#include "internal/label_cells.h"
#include "xsect/common/errors.h"

namespace xsect::core::internal {
namespace {

using IA = CGAL::Interval_nt<true>;  // protected: sets the rounding mode itself

IA eval(const K::Vector_3& g, const FT& c, const K::Point_3& p) {
  return IA(CGAL::to_interval(g.x())) * IA(CGAL::to_interval(p.x())) +
         IA(CGAL::to_interval(g.y())) * IA(CGAL::to_interval(p.y())) +
         IA(CGAL::to_interval(g.z())) * IA(CGAL::to_interval(p.z())) + IA(CGAL::to_interval(c));
}

}  // namespace

void split_label_cells(Diagram& d, const std::vector<Piece>& pieces,
                       const std::vector<ExtendedImage>& images, int threads) {
  // Intern every prism plane first (the table is not thread-safe for intern()).
  std::vector<std::vector<std::vector<OrientedPlane>>> prism(images.size());
  for (std::size_t i = 0; i < images.size(); ++i) {
    prism[i].resize(images[i].polygons.size());
    for (std::size_t k = 0; k < images[i].polygons.size(); ++k)
      for (const auto& pl : images[i].polygons[k].prism) prism[i][k].push_back(d.planes.intern(pl));
  }
  std::vector<std::vector<DiagramCell>> out(d.cells.size());
  parallel_for(d.cells.size(), threads, [&](std::size_t ci) {
    DiagramCell& c = d.cells[ci];
    const Piece& owner = pieces[std::size_t(c.owner)];
    const bool has_image = owner.section >= 0 && std::size_t(owner.section) < images.size() &&
                           !images[std::size_t(owner.section)].empty();
    if (!has_image) {
      c.label = owner.label;
      return;
    }
    const ExtendedImage& im = images[std::size_t(owner.section)];
    double lo[2] = {HUGE_VAL, HUGE_VAL}, hi[2] = {-HUGE_VAL, -HUGE_VAL};
    for (const auto& v : c.poly.vertices) {
      const IA s = eval(im.s_grad, im.s_const, v), t = eval(im.t_grad, im.t_const, v);
      lo[0] = std::min(lo[0], s.inf());
      hi[0] = std::max(hi[0], s.sup());
      lo[1] = std::min(lo[1], t.inf());
      hi[1] = std::max(hi[1], t.sup());
    }
    const std::vector<int> cand = im.candidates(lo, hi);
    XSECT_CHECK(!cand.empty(), "label cell projects outside its section's extended image");
    bool uniform = true;
    for (int k : cand) uniform &= im.polygons[std::size_t(k)].label == im.polygons[std::size_t(cand[0])].label;
    if (uniform) {
      c.label = im.polygons[std::size_t(cand[0])].label;
      return;
    }
    const auto& planes = prism[std::size_t(owner.section)];
    for (int k : cand) {
      // Cheap exact rejection / containment by vertex sides first.
      bool outside = false, contained = true;
      for (const OrientedPlane& h : planes[std::size_t(k)]) {
        const int s = side_of(c.poly, h, d.planes);
        if (s > 0) {
          outside = true;
          break;
        }
        contained &= s < 0;
      }
      if (outside) continue;
      if (contained) {
        out[ci].clear();
        out[ci].push_back({c.poly, c.owner, im.polygons[std::size_t(k)].label});
        return;
      }
      std::optional<ConvexPolyhedron> cur = c.poly;
      for (const OrientedPlane& h : planes[std::size_t(k)]) {
        ClipResult r = clip(*cur, h, d.planes);
        cur = std::move(r.inside);
        if (!cur) break;
      }
      if (cur) out[ci].push_back({std::move(*cur), c.owner, im.polygons[std::size_t(k)].label});
    }
    XSECT_CHECK(!out[ci].empty(), "label split of a cell lost all of it");
    // The candidates came from interval boxes, whose width depends on which exact values
    // were evaluated before (e.g. by a stage dump): polygons that merely touch the cell
    // make it non-uniform above. The exact parts decide: a cell whose full-dimensional parts
    // all have one label is not split, so the decomposition is the same in every run.
    bool one_label = true;
    for (const auto& part : out[ci]) one_label &= part.label == out[ci][0].label;
    if (one_label) {
      c.label = out[ci][0].label;
      out[ci].clear();
    }
  });
  std::vector<DiagramCell> cells;
  cells.reserve(d.cells.size());
  for (std::size_t ci = 0; ci < d.cells.size(); ++ci) {
    if (out[ci].empty()) {
      cells.push_back(std::move(d.cells[ci]));
    } else {
      for (auto& p : out[ci]) cells.push_back(std::move(p));
    }
  }
  d.cells = std::move(cells);
}

}  // namespace xsect::core::internal
