// The exact minimization diagram of the front pieces (internal/diagram_build.h).
#include <algorithm>
#include <map>
#include <optional>

#include "internal/cell_merge.h"
#include "internal/diagram_build.h"
#include "internal/diagram_parallel.h"
#include "internal/label_cells.h"
#include "xsect/common/errors.h"

namespace xsect::core::internal {
namespace {

bool overlaps(const CGAL::Bbox_3& a, const CGAL::Bbox_3& b) {
  return a.xmin() <= b.xmax() && b.xmin() <= a.xmax() && a.ymin() <= b.ymax() &&
         b.ymin() <= a.ymax() && a.zmin() <= b.zmax() && b.zmin() <= a.zmax();
}

/// The halfspace {f <= g} of two affine arrival times, or a constant verdict.
struct Difference {
  enum Kind { plane, everywhere, nowhere } kind = nowhere;
  OrientedPlane h;
};

struct InsertedPiece {
  int index = 0;
  int section = 0;
  std::vector<OrientedPlane> omega;  ///< halfspaces whose intersection (with the box) is Ω
  CGAL::Bbox_3 bbox;                 ///< of the exact Ω
};

/// Inserts piece `ip` into cell `c`; returns the replacement cells, or nothing if the
/// winner region c ∩ Ω ∩ {f < g for every owner g} is not full-dimensional. `diffs` holds
/// {f <= g} for c.owner, then for each co-owner. `label_on_cell(poly)` is the label the
/// piece carries on all of poly, or -1 (internal/label_cells.h).
/// Whether c may meet Ω's interior (no halfspace of Ω excludes all of c); `bounds`
/// receives Ω's halfspaces that do not contain all of c.
bool meets_omega(const ConvexPolyhedron& c, const InsertedPiece& ip, const PlaneTable& t,
                 std::vector<OrientedPlane>& bounds) {
  for (const auto& b : ip.omega) {
    const int s = side_of(c, b, t);
    if (s > 0) return false;  // c misses Ω's interior
    if (s == 0) bounds.push_back(b);
  }
  return true;
}

/// `bounds`: from meets_omega (true).
template <class LabelOn>
std::optional<std::vector<DiagramCell>> insert_into(const DiagramCell& c, const InsertedPiece& ip,
                                                    const std::vector<OrientedPlane>& bounds,
                                                    const std::vector<Difference>& diffs,
                                                    const PlaneTable& t, LabelOn&& label_on_cell) {
  std::vector<OrientedPlane> cut;  // the halfspaces {f < g} that do not contain all of c
  for (const Difference& d : diffs) {
    if (d.kind == Difference::nowhere) return std::nullopt;
    if (d.kind == Difference::everywhere) continue;
    const int s = side_of(c.poly, d.h, t);
    if (s > 0) return std::nullopt;  // f >= g on all of c
    if (s == 0) cut.push_back(d.h);
  }
  // Envelope: every owner of c and the new piece carry one label on all of c ∩ Ω.
  // Box faces never join: inserted first, they cut the box into its six pyramids (one
  // owner each), which later insertions clip by one plane each; as co-owners of one cell
  // they made every later insertion clip by six (parallel phantom: 4,019 diagram cells
  // against 1,234).
  const bool may_join = ip.section >= 0;
  if (may_join && c.uniform >= 0 && bounds.empty() && label_on_cell(c.poly) == c.uniform) {
    // c ⊂ Ω: the piece joins the owners; no geometry changes.
    DiagramCell joined = c;
    joined.co_owners.push_back(ip.index);
    return std::vector<DiagramCell>{std::move(joined)};
  }
  auto part = [&](ConvexPolyhedron&& p) {
    DiagramCell r;
    r.poly = std::move(p);
    r.owner = c.owner;
    r.co_owners = c.co_owners;
    r.uniform = c.uniform;
    return r;
  };
  std::vector<DiagramCell> parts;
  ConvexPolyhedron cur = c.poly;
  for (const auto& b : bounds) {
    ClipResult r = clip(cur, b, t);
    if (!r.inside) return std::nullopt;
    if (r.outside) parts.push_back(part(std::move(*r.outside)));
    cur = std::move(*r.inside);
  }
  if (may_join && c.uniform >= 0 && !bounds.empty() && label_on_cell(cur) == c.uniform) {
    // The piece joins the owners on c ∩ Ω, provided it wins somewhere there (else c would
    // be cut along Ω for nothing).
    ConvexPolyhedron w = cur;
    for (const auto& h : cut) {
      ClipResult r = clip(w, h, t);
      if (!r.inside) return std::nullopt;
      w = std::move(*r.inside);
    }
    DiagramCell joined = part(std::move(cur));
    joined.co_owners.push_back(ip.index);
    parts.push_back(std::move(joined));
    return parts;
  }
  for (const auto& h : cut) {
    ClipResult r = clip(cur, h, t);
    if (!r.inside) return std::nullopt;
    if (r.outside) parts.push_back(part(std::move(*r.outside)));
    cur = std::move(*r.inside);
  }
  DiagramCell winner;
  winner.uniform = label_on_cell(cur);
  winner.poly = std::move(cur);
  winner.owner = ip.index;
  parts.push_back(std::move(winner));
  return parts;
}

}  // namespace

Diagram build_diagram(const std::vector<Piece>& pieces, const std::vector<ExtendedImage>& images,
                      const Box3& box, int threads, const Progress& progress) {
  XSECT_CHECK(!pieces.empty(), "no pieces");
  XSECT_CHECK(pieces[0].bounds.empty(), "the first piece must cover the box");
  Diagram d;
  ConvexPolyhedron box_poly = make_box_polyhedron(box, d.planes, &d.box_planes);
  {
    DiagramCell all;
    all.poly = box_poly;
    all.owner = 0;
    all.uniform = uniform_piece_label(box_poly, pieces[0], images);
    d.cells.push_back(std::move(all));
  }
  d.pieces_used = 1;

  std::map<std::pair<int, int>, Difference> differences;
  auto difference = [&](int f, int g) -> Difference {
    auto it = differences.find({f, g});
    if (it != differences.end()) return it->second;
    const K::Vector_3 grad = pieces[f].tau_grad - pieces[g].tau_grad;
    const FT c = pieces[f].tau_const - pieces[g].tau_const;
    Difference r;
    if (grad == CGAL::NULL_VECTOR)
      r.kind = CGAL::is_negative(c) ? Difference::everywhere : Difference::nowhere;
    else {
      r.kind = Difference::plane;
      r.h = d.planes.intern(K::Plane_3(grad.x(), grad.y(), grad.z(), c));
    }
    differences.emplace(std::make_pair(f, g), r);
    return r;
  };

  // Pieces of one section with the same affine arrival time (every upper piece h >= a/w
  // has tau = h, every lower one -h, the convex parts of one exterior-skeleton face share
  // a/w) are one owner: the cell's time and label (the section's image) are the same
  // whichever of them owns it, a later one never takes a cell from an earlier one (tie),
  // and cells of one owner merge (cell_merge.h). As distinct owners they cut the diagram
  // along every piece boundary for nothing. owner_of[pi] = the first such piece (with the
  // same Piece::label: hand-made pieces without an image carry their own label).
  std::vector<int> owner_of(pieces.size());
  {
    std::map<int, std::vector<int>> reps;  // section -> distinct-time pieces so far
    for (std::size_t pi = 0; pi < pieces.size(); ++pi) {
      const Piece& p = pieces[pi];
      owner_of[pi] = static_cast<int>(pi);
      if (p.section < 0) continue;  // box faces: one piece each
      auto& r = reps[p.section];
      for (int q : r)
        if (pieces[std::size_t(q)].label == p.label && pieces[std::size_t(q)].tau_const == p.tau_const &&
            pieces[std::size_t(q)].tau_grad == p.tau_grad) {
          owner_of[pi] = q;
          break;
        }
      if (owner_of[pi] == static_cast<int>(pi)) r.push_back(owner_of[pi]);
    }
  }

  // Inserts piece pi (nothing if it is not full-dimensional or wins nowhere).
  auto insert_piece = [&](std::size_t pi) {
    const Piece& piece = pieces[pi];
    InsertedPiece ip;
    std::vector<std::vector<OrientedPlane>> bounds;  // per candidate: Ω's cutting halfspaces
    ip.index = owner_of[pi];
    ip.section = piece.section;
    // Exact Ω: drop pieces that are not full-dimensional.
    ConvexPolyhedron omega = box_poly;
    bool full = true;
    for (const auto& b : piece.bounds) {
      const OrientedPlane h = d.planes.intern(b);
      ClipResult r = clip(omega, h, d.planes);
      if (!r.inside) {
        full = false;
        break;
      }
      if (r.outside) ip.omega.push_back(h);  // redundant bounds are skipped
      omega = std::move(*r.inside);
    }
    if (!full) return;
    ++d.pieces_used;
    ip.bbox = omega.bbox;

    std::vector<std::size_t> candidates;
    for (std::size_t ci = 0; ci < d.cells.size(); ++ci)
      if (overlaps(d.cells[ci].poly.bbox, ip.bbox)) candidates.push_back(ci);
    // Ω first: its planes are interned already, and most boxes that overlap miss Ω (fan
    // phantom: 95% of 1.3M candidates change nothing); the time differences, interned
    // (an exact evaluation each), only for the cells that meet it.
    {
      std::vector<std::vector<OrientedPlane>> b(candidates.size());
      std::vector<char> meets(candidates.size());
      parallel_for(candidates.size(), threads, [&](std::size_t k) {
        meets[k] = meets_omega(d.cells[candidates[k]].poly, ip, d.planes, b[k]);
      });
      std::size_t n = 0;
      for (std::size_t k = 0; k < candidates.size(); ++k)
        if (meets[k]) {
          candidates[n] = candidates[k];
          if (n != k) b[n] = std::move(b[k]);
          ++n;
        }
      candidates.resize(n);
      b.resize(n);
      bounds.swap(b);
    }
    if (candidates.empty()) return;
    // Differences are interned here (the plane table is not thread-safe for intern()).
    std::vector<std::vector<Difference>> diffs(candidates.size());
    for (std::size_t k = 0; k < candidates.size(); ++k) {
      const DiagramCell& c = d.cells[candidates[k]];
      diffs[k].push_back(difference(ip.index, c.owner));
      for (int g : c.co_owners) diffs[k].push_back(difference(ip.index, g));
    }

    std::vector<std::optional<std::vector<DiagramCell>>> out(candidates.size());
    parallel_for(candidates.size(), threads, [&](std::size_t k) {
      out[k] = insert_into(d.cells[candidates[k]], ip, bounds[k], diffs[k], d.planes, [&](const ConvexPolyhedron& p) {
        return uniform_piece_label(p, piece, images);
      });
    });

    bool any = false;
    for (const auto& o : out) any |= o.has_value();
    if (!any) return;
    std::vector<DiagramCell> next;
    next.reserve(d.cells.size() + candidates.size() * 2);
    std::size_t k = 0;
    for (std::size_t ci = 0; ci < d.cells.size(); ++ci) {
      if (k < candidates.size() && candidates[k] == ci) {
        if (out[k]) {
          for (auto& part : *out[k]) next.push_back(std::move(part));
          ++k;
          continue;
        }
        ++k;
      }
      next.push_back(std::move(d.cells[ci]));
    }
    d.cells = std::move(next);
  };

  // Merging (internal/cell_merge.h) after every section's pieces, and whenever the count
  // has grown by half since the last merge, so the peak cell count drops too: same-owner
  // neighbours with a convex union become one cell (insertion splits cells, never joins).
  const std::size_t np = pieces.size();
  std::size_t merged_count = d.cells.size();
  for (std::size_t pi = 1; pi < np; ++pi) {
    progress("diagram", double(pi) / double(np));
    insert_piece(pi);
    const bool section_done = pi + 1 == np || pieces[pi + 1].section != pieces[pi].section;
    if (section_done || 2 * d.cells.size() > 3 * merged_count) {
      // Passes that merge less than 1% of the cells are left to the next call (each pass
      // scans every cell's faces); the last call runs to the end.
      const bool last = pi + 1 == np;
      const MergeStats ms = merge_cells(d.cells, box_poly, d.planes, threads, 16,
                                        last ? 1 : std::max<std::size_t>(1, d.cells.size() / 100));
      d.merges += ms.merges;
      merged_count = d.cells.size();
    }
  }
  progress("diagram", 1.0);
  return d;
}

}  // namespace xsect::core::internal
