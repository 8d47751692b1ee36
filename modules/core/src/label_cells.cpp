// Label cells: diagram cells split by the owner's extended-image prisms (internal/label_cells.h).
#include <CGAL/Interval_nt.h>

#include <algorithm>
#include <array>
#include <cstring>

#include "internal/diagram_parallel.h"
#include "internal/label_cells.h"
#include "xsect/common/errors.h"

namespace xsect::core::internal {
namespace {

// Unprotected: the callers switch the rounding mode once per cell (a protected interval
// switches it twice per operation: that was most of uniform_image_label's time).
using IA = CGAL::Interval_nt<false>;

/// g . p + c on the interval approximations (CGAL::approx: no lazy coordinate nodes, which
/// p.x() etc. would construct). \pre the rounding mode is set for intervals.
IA eval(const K::Vector_3& g, const FT& c, const K::Point_3& p) {
  const auto& G = CGAL::approx(g);
  const auto& P = CGAL::approx(p);
  return G.x() * P.x() + G.y() * P.y() + G.z() * P.z() + CGAL::approx(c);
}

}  // namespace

std::int32_t uniform_image_label(const ConvexPolyhedron& p, const ExtendedImage& im,
                                 std::vector<int>* candidates) {
  double lo[2] = {HUGE_VAL, HUGE_VAL}, hi[2] = {-HUGE_VAL, -HUGE_VAL};
  thread_local std::vector<std::array<IA, 2>> foot;  // interval (s, t) of every vertex
  foot.clear();
  {
    CGAL::Protect_FPU_rounding<true> guard;  // (released before the grid's double arithmetic)
    for (const auto& v : p.vertices) {
      const IA s = eval(im.s_grad, im.s_const, v), t = eval(im.t_grad, im.t_const, v);
      foot.push_back({s, t});
      lo[0] = std::min(lo[0], s.inf());
      hi[0] = std::max(hi[0], s.sup());
      lo[1] = std::min(lo[1], t.inf());
      hi[1] = std::max(hi[1], t.sup());
    }
  }
  std::vector<int> cand = im.candidates(lo, hi);
  std::int32_t label = cand.empty() ? -1 : im.polygons[std::size_t(cand[0])].label;
  for (int k : cand)
    if (im.polygons[std::size_t(k)].label != label) label = -1;
  if (candidates) {
    *candidates = std::move(cand);
    return label;
  }
  if (label >= 0 || cand.empty()) return label;
  // Bounding boxes of long convex polygons overlap a lot: drop the candidates the cell's
  // projection is certainly outside of (one polygon edge with every projected vertex
  // strictly on its outer side, in interval arithmetic; an uncertain sign keeps the
  // candidate), then decide again.
  label = -1;
  CGAL::Protect_FPU_rounding<true> guard;
  for (int k : cand) {
    const ImagePolygon& ip = im.polygons[std::size_t(k)];
    bool outside = false;
    for (std::size_t e = 0, m = ip.ring.size(); e < m && !outside; ++e) {
      const K::Point_2 &a = ip.ring[e], &b = ip.ring[(e + 1) % m];
      const auto &A = CGAL::approx(a), &B = CGAL::approx(b);
      const IA ax = A.x(), ay = A.y();
      const IA dx = B.x() - ax, dy = B.y() - ay;
      outside = true;
      for (const auto& f : foot)
        if (!CGAL::certainly(dx * (f[1] - ay) - dy * (f[0] - ax) < 0)) {  // not surely right of a->b
          outside = false;
          break;
        }
    }
    if (outside) continue;
    if (label >= 0 && ip.label != label) return -1;
    label = ip.label;
  }
  return label;
}

std::int32_t uniform_piece_label(const ConvexPolyhedron& p, const Piece& pc,
                                 const std::vector<ExtendedImage>& images) {
  const bool has_image = pc.section >= 0 && std::size_t(pc.section) < images.size() &&
                         !images[std::size_t(pc.section)].empty();
  return has_image ? uniform_image_label(p, images[std::size_t(pc.section)]) : pc.label;
}

void split_label_cells(Diagram& d, const std::vector<Piece>& pieces,
                       const std::vector<ExtendedImage>& images, int threads) {
  // Intern every prism plane first (the table is not thread-safe for intern()).
  std::vector<std::vector<std::vector<OrientedPlane>>> prism(images.size());
  for (std::size_t i = 0; i < images.size(); ++i) {
    prism[i].resize(images[i].polygons.size());
    for (std::size_t k = 0; k < images[i].polygons.size(); ++k)
      for (const auto& pl : images[i].polygons[k].prism) prism[i][k].push_back(d.planes.intern(pl));
  }
  d.prism_sections.assign(d.planes.size(), {});
  for (std::size_t i = 0; i < images.size(); ++i)
    for (const auto& poly : prism[i])
      for (const OrientedPlane& h : poly) {
        auto& v = d.prism_sections[std::size_t(h.id)];
        if (v.empty() || v.back() != int(i)) v.push_back(int(i));  // sections in order
      }
  std::vector<std::vector<DiagramCell>> out(d.cells.size());
  parallel_for(d.cells.size(), threads, [&](std::size_t ci) {
    DiagramCell& c = d.cells[ci];
    const Piece& owner = pieces[std::size_t(c.owner)];
    const bool has_image = owner.section >= 0 && std::size_t(owner.section) < images.size() &&
                           !images[std::size_t(owner.section)].empty();
    if (c.uniform >= 0) {  // known from the diagram (every owner carries it on all of c)
      c.label = c.uniform;
      return;
    }
    if (!has_image) {
      c.label = owner.label;
      return;
    }
    const ExtendedImage& im = images[std::size_t(owner.section)];
    std::vector<int> cand;
    const std::int32_t uniform = uniform_image_label(c.poly, im, &cand);
    XSECT_CHECK(!cand.empty(), "label cell projects outside its section's extended image");
    if (uniform >= 0) {
      c.label = uniform;
      return;
    }
    const auto& planes = prism[std::size_t(owner.section)];
    // Pass 1, sides only: candidates the cell is outside of are dropped; one that holds the
    // cell gives it whole. If the rest carry one label, every full-dimensional part would
    // (the parts are inside those candidates): the cell is not split, and no clip is made.
    thread_local std::vector<signed char> sides;  // per survivor, one side per prism plane
    thread_local std::vector<std::pair<int, std::size_t>> survivors;  // (candidate, offset in sides)
    sides.clear();
    survivors.clear();
    bool one_label = true;
    for (int k : cand) {
      // Cheap exact rejection / containment by vertex sides first.
      const std::size_t at = sides.size();
      bool outside = false, contained = true;
      for (const OrientedPlane& h : planes[std::size_t(k)]) {
        const int s = side_of(c.poly, h, d.planes);
        if (s > 0) {
          outside = true;
          break;
        }
        sides.push_back(static_cast<signed char>(s));
        contained &= s < 0;
      }
      if (outside) {
        sides.resize(at);
        continue;
      }
      if (contained) {
        out[ci].clear();
        out[ci].push_back({c.poly, c.owner, im.polygons[std::size_t(k)].label, -1, {}, false});
        return;
      }
      one_label &= survivors.empty() || im.polygons[std::size_t(k)].label ==
                                            im.polygons[std::size_t(survivors[0].first)].label;
      survivors.emplace_back(k, at);
    }
    XSECT_CHECK(!survivors.empty(), "label split of a cell lost all of it");
    if (one_label) {
      c.label = im.polygons[std::size_t(survivors[0].first)].label;
      return;
    }
    // Pass 2: clip by the prism planes that cut the cell only (a plane whose closed
    // negative side holds the cell holds every part of it), starting from the cell itself
    // (no copy).
    std::vector<DiagramCell> parts;
    parts.reserve(survivors.size());
    for (const auto& [k, at] : survivors) {
      const auto& prism_k = planes[std::size_t(k)];
      std::optional<ConvexPolyhedron> cur;
      const ConvexPolyhedron* src = &c.poly;  // the part so far; null once it is empty
      for (std::size_t e = 0; e < prism_k.size() && src; ++e) {
        if (sides[at + e] < 0) continue;
        cur = clip(*src, prism_k[e], d.planes, /*with_outside=*/false).inside;
        src = cur ? &*cur : nullptr;
      }
      if (src) parts.push_back({cur ? std::move(*cur) : c.poly, c.owner, im.polygons[std::size_t(k)].label, -1, {}, false});
    }
    XSECT_CHECK(!parts.empty(), "label split of a cell lost all of it");
    // The candidates came from interval boxes, whose width depends on which exact values
    // were evaluated before (e.g. by a stage dump): polygons that merely touch the cell
    // make it non-uniform above. The exact parts decide: a cell whose full-dimensional parts
    // all have one label is not split, so the decomposition is the same in every run.
    one_label = true;
    for (const auto& part : parts) one_label &= part.label == parts[0].label;
    if (one_label)
      c.label = parts[0].label;
    else
      out[ci] = std::move(parts);
  });
  // The new cell list in the old order, each cell's parts in its place: offsets, then the
  // moves in parallel (the serial rebuild was ~20% of the stage at 100 sections).
  std::vector<std::size_t> at(d.cells.size() + 1, 0);
  bool replaced = false;  // some cell is replaced by its parts (also by one: a contained cell)
  for (std::size_t ci = 0; ci < d.cells.size(); ++ci) {
    at[ci + 1] = at[ci] + std::max<std::size_t>(1, out[ci].size());
    replaced |= !out[ci].empty();
  }
  if (!replaced) return;
  std::vector<DiagramCell> cells;
  cells.reserve(at.back());
  {
    // The new storage is first touched on the pool, as raw bytes before any cell lives in
    // it: its page faults (fresh memory, ~115 MB at 100 sections) were ~0.25 s of serial
    // time in the default construction below, which now runs on faulted pages.
    unsigned char* raw = reinterpret_cast<unsigned char*>(cells.data());
    const std::size_t bytes = at.back() * sizeof(DiagramCell), chunk = std::size_t(1) << 20;
    parallel_for((bytes + chunk - 1) / chunk, threads,
                 [&](std::size_t b) { std::memset(raw + b * chunk, 0, std::min(chunk, bytes - b * chunk)); });
  }
  cells.resize(at.back());
  parallel_for(d.cells.size(), threads, [&](std::size_t ci) {
    if (out[ci].empty()) {
      cells[at[ci]] = std::move(d.cells[ci]);
    } else {
      for (std::size_t k = 0; k < out[ci].size(); ++k) cells[at[ci] + k] = std::move(out[ci][k]);
      out[ci] = std::vector<DiagramCell>();  // freed here, on the pool
    }
  });
  d.cells = std::move(cells);
}

}  // namespace xsect::core::internal
