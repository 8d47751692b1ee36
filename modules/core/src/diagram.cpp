// The exact minimization diagram of the front pieces (internal/diagram_build.h).
#include <algorithm>
#include <atomic>
#include <cstdint>
#include <limits>
#include <map>
#include <optional>
#include <unordered_map>

#include "internal/cell_merge.h"
#include "internal/diagram_build.h"
#include "internal/diagram_parallel.h"
#include "internal/insertion_order.h"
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

using IA = CGAL::Interval_nt<false>;  // callers protect the rounding mode

/// Sign of the oriented plane `h` on all of `bb`, when the interval evaluation over the box
/// decides it: +1 strictly positive everywhere on bb, -1 strictly negative, 0 unknown. The
/// bbox of a cell is conservative (it holds the exact vertices) and the plane's interval
/// approximation holds its exact coefficients, so +1 means every vertex is strictly on the
/// positive side (side_of would be +1), -1 every vertex strictly on the negative side. A
/// filter, not a tolerance: 0 leaves the decision to the exact side tests.
/// \pre the FPU rounding mode is protected (CGAL::Protect_FPU_rounding).
int box_sign(const CGAL::Bbox_3& bb, const K::Plane_3& h) {
  const auto& H = CGAL::approx(h);
  const IA s = H.a() * IA(bb.xmin(), bb.xmax()) + H.b() * IA(bb.ymin(), bb.ymax()) +
               H.c() * IA(bb.zmin(), bb.zmax()) + H.d();
  if (s.inf() > 0) return 1;
  if (s.sup() < 0) return -1;
  return 0;
}

/// Adds piece `f` to the owners of `c`, keeping `owner` the lowest piece index and
/// `co_owners` ascending (as inserting in index order gives), whatever the insertion order.
void add_owner(DiagramCell& c, int f) {
  if (f < c.owner) std::swap(f, c.owner);
  c.co_owners.insert(std::upper_bound(c.co_owners.begin(), c.co_owners.end(), f), f);
}

/// What inserting a piece does to one cell.
struct Insertion {
  enum Kind { untouched, join, replace } kind = untouched;
  std::vector<DiagramCell> parts;  ///< replace: the cells that take c's place (a partition of c)
};

/// Halfspaces of a candidate already known (by box_sign) to contain the whole cell: bit k
/// for the k-th difference (owner, then co-owners), bit 32 + k for Ω's k-th bound.
using KnownInside = std::uint64_t;

/// Inserts piece `ip` into cell `c`. untouched: the winner region
/// c ∩ Ω ∩ {f < g for every owner g} is not full-dimensional. join: c ⊂ Ω and the piece
/// carries c's uniform label on all of c, so it becomes a co-owner (no geometry changes).
/// replace: the cells that replace c. `diff_of[g]` holds {f <= g} for every owner g of c.
/// `label_on_cell(poly)` is the label the piece carries on all of poly, or -1
/// (internal/label_cells.h). The cell's polyhedron is clipped in place of a copy.
template <class LabelOn>
Insertion insert_into(const DiagramCell& c, const InsertedPiece& ip,
                      const std::vector<Difference>& diff_of, KnownInside known,
                      const PlaneTable& t, LabelOn&& label_on_cell) {
  Insertion none;
  std::vector<OrientedPlane> cut;  // the halfspaces {f < g} that do not contain all of c
  const std::size_t nowners = 1 + c.co_owners.size();
  for (std::size_t k = 0; k < nowners; ++k) {
    const Difference& d = diff_of[std::size_t(k == 0 ? c.owner : c.co_owners[k - 1])];
    if (d.kind == Difference::nowhere) return none;
    if (d.kind == Difference::everywhere) continue;
    if (k < 32 && (known >> k & 1)) continue;  // contains c (interval filter)
    const int s = side_of(c.poly, d.h, t);
    if (s > 0) return none;  // f >= g on all of c
    if (s == 0) cut.push_back(d.h);
  }
  std::vector<OrientedPlane> bounds;  // Ω's halfspaces that do not contain all of c
  for (std::size_t k = 0; k < ip.omega.size(); ++k) {
    const OrientedPlane b = ip.omega[k];
    if (k < 32 && (known >> (32 + k) & 1)) continue;
    const int s = side_of(c.poly, b, t);
    if (s > 0) return none;  // c misses Ω's interior
    if (s == 0) bounds.push_back(b);
  }
  // Envelope: every owner of c and the new piece carry one label on all of c ∩ Ω.
  // Box faces never join: inserted first, they cut the box into its six pyramids (one
  // owner each), which later insertions clip by one plane each; as co-owners of one cell
  // they made every later insertion clip by six (parallel phantom: 4,019 diagram cells
  // against 1,234).
  const bool may_join = ip.section >= 0;
  if (may_join && c.uniform >= 0 && bounds.empty() && label_on_cell(c.poly) == c.uniform) {
    Insertion j;  // c ⊂ Ω: the piece joins the owners
    j.kind = Insertion::join;
    return j;
  }
  auto part = [&](ConvexPolyhedron&& p) {
    DiagramCell r;
    r.poly = std::move(p);
    r.owner = c.owner;
    r.co_owners = c.co_owners;
    r.uniform = c.uniform;
    return r;
  };
  Insertion out;
  out.kind = Insertion::replace;
  std::vector<DiagramCell>& parts = out.parts;
  // The current region: c's own polyhedron until the first clip (no copy).
  std::optional<ConvexPolyhedron> owned;
  const ConvexPolyhedron* cur = &c.poly;
  auto keep_inside = [&](ClipResult& r) {
    owned = std::move(*r.inside);
    cur = &*owned;
  };
  for (const auto& b : bounds) {
    ClipResult r = clip(*cur, b, t);
    if (!r.inside) return none;
    if (r.outside) parts.push_back(part(std::move(*r.outside)));
    keep_inside(r);
  }
  if (may_join && c.uniform >= 0 && !bounds.empty() && label_on_cell(*cur) == c.uniform) {
    // The piece joins the owners on c ∩ Ω, provided it wins somewhere there (else c would
    // be cut along Ω for nothing).
    std::optional<ConvexPolyhedron> w;
    const ConvexPolyhedron* wp = cur;
    for (const auto& h : cut) {
      ClipResult r = clip(*wp, h, t);
      if (!r.inside) return none;
      w = std::move(*r.inside);
      wp = &*w;
    }
    DiagramCell joined = part(owned ? std::move(*owned) : ConvexPolyhedron(c.poly));
    add_owner(joined, ip.index);
    parts.push_back(std::move(joined));
    return out;
  }
  for (const auto& h : cut) {
    ClipResult r = clip(*cur, h, t);
    if (!r.inside) return none;
    if (r.outside) parts.push_back(part(std::move(*r.outside)));
    keep_inside(r);
  }
  DiagramCell winner;
  winner.uniform = label_on_cell(*cur);
  winner.poly = owned ? std::move(*owned) : c.poly;
  winner.owner = ip.index;
  parts.push_back(std::move(winner));
  return out;
}

}  // namespace

Diagram build_diagram(const std::vector<Piece>& pieces, const std::vector<ExtendedImage>& images,
                      const Box3& box, int threads, const Progress& progress,
                      std::vector<int> section_order) {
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

  // {f <= g} for the piece f being inserted, by owner g (filled for the owners met:
  // `diff_piece[g] == f`). Interned sequentially (the plane table is not thread-safe for
  // intern()), so the parallel part only reads.
  const std::size_t np = pieces.size();
  std::vector<Difference> diff_of(np);
  std::vector<int> diff_piece(np, -1);
  // The pieces of one owner (below) are inserted interleaved with those of the section's
  // other owners, so diff_of is refilled per piece: the differences of the section's
  // owners are kept here, keyed f * np + g, until the next section (interning is an exact
  // evaluation and an ordered search; fan phantom: 17% of the run before this cache).
  std::unordered_map<std::uint64_t, Difference> section_diffs;
  int diffs_section = std::numeric_limits<int>::min();
  // Each piece's arrival time in integers, tau = (n·(y, 1)) / l with l > 0 (the lcm of its
  // exact rationals' denominators), computed on first use (serial, like difference()).
  struct TimeInt {
    std::array<mpz_class, 4> n;
    mpz_class l;
    bool set = false;
  };
  std::vector<TimeInt> time_ints(np);
  auto time_int = [&](int p) -> const TimeInt& {
    TimeInt& t = time_ints[std::size_t(p)];
    if (!t.set) {
      const auto& gr = CGAL::exact(pieces[std::size_t(p)].tau_grad);
      t.n = integer_coefficients(
          std::array<K::Exact_kernel::FT, 4>{gr.x(), gr.y(), gr.z(), CGAL::exact(pieces[std::size_t(p)].tau_const)}, &t.l);
      t.set = true;
    }
    return t;
  };
  auto difference = [&](int f, int g) -> const Difference& {
    Difference& r = diff_of[std::size_t(g)];
    if (diff_piece[std::size_t(g)] == f) return r;
    diff_piece[std::size_t(g)] = f;
    if (pieces[std::size_t(f)].section != diffs_section) {
      section_diffs.clear();
      diffs_section = pieces[std::size_t(f)].section;
    }
    const std::uint64_t key = std::uint64_t(f) * np + std::uint64_t(g);
    if (auto it = section_diffs.find(key); it != section_diffs.end()) return r = it->second;
    // tau_f - tau_g = (n_f·(y, 1) L_g - n_g·(y, 1) L_f) / (L_f L_g) with the integer times
    // below: an integer plane of the same sign, no rational arithmetic (no gcds).
    const TimeInt &F = time_int(f), &G = time_int(g);
    std::array<mpz_class, 4> h;
    for (std::size_t i = 0; i < 4; ++i) {
      mpz_mul(h[i].get_mpz_t(), F.n[i].get_mpz_t(), G.l.get_mpz_t());
      mpz_submul(h[i].get_mpz_t(), G.n[i].get_mpz_t(), F.l.get_mpz_t());
    }
    r = Difference{};
    // f = g + c: f wins everywhere if c < 0, nowhere if c > 0; on an exact tie (c = 0) the
    // piece first in input order wins (DESIGN §2), whatever the insertion order.
    if (sgn(h[0]) == 0 && sgn(h[1]) == 0 && sgn(h[2]) == 0)
      r.kind = sgn(h[3]) < 0 || (sgn(h[3]) == 0 && f < g) ? Difference::everywhere : Difference::nowhere;
    else {
      r.kind = Difference::plane;
      r.h = d.planes.intern_integers(std::move(h));
    }
    section_diffs.emplace(key, r);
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
        if (pieces[std::size_t(q)].label == p.label &&
            CGAL::exact(pieces[std::size_t(q)].tau_const) == CGAL::exact(p.tau_const) &&
            CGAL::exact(pieces[std::size_t(q)].tau_grad) == CGAL::exact(p.tau_grad)) {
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

    // Cheap rejection of every cell: bounding boxes, then the sign of Ω's bounds and of the
    // differences {f <= g} over the cell's bounding box (interval arithmetic, box_sign). A
    // cell rejected here is one the exact test would reject too; halfspaces found to
    // contain the cell's box are not tested again. In parallel over fixed blocks of cells
    // (per-block results concatenated in order: independent of `threads`), in two rounds
    // around the sequential interning of the differences with the owners met (the plane
    // table is not thread-safe for intern()).
    constexpr std::size_t kBlock = 1024;
    std::vector<std::size_t> candidates;
    std::vector<KnownInside> known;
    // Ω's bounds over the cell's box: false = rejected. \pre rounding mode protected. (No
    // plane references kept: difference() may grow the table.)
    auto omega_filter = [&](const CGAL::Bbox_3& bb, KnownInside& in) {
      if (!overlaps(bb, ip.bbox)) return false;
      for (std::size_t k = 0; k < ip.omega.size(); ++k) {
        const int s = box_sign(bb, d.planes.oriented(ip.omega[k]));
        if (s > 0) return false;
        if (s < 0 && k < 32) in |= KnownInside(1) << (32 + k);
      }
      return true;
    };
    // Every owner met gets its difference (memoised per owner for this piece), in cell
    // order, whichever filter rejects the cell later: the same planes, interned in the same
    // order, for any `threads`.
    auto intern_owners = [&](const DiagramCell& c) {
      difference(ip.index, c.owner);
      for (int g : c.co_owners) difference(ip.index, g);
    };
    // The differences {f <= g} over the cell's box (diff_of holds every owner's).
    auto owner_filter = [&](const DiagramCell& c, KnownInside& in) {
      const std::size_t nowners = 1 + c.co_owners.size();
      for (std::size_t k = 0; k < nowners; ++k) {
        const Difference& df = diff_of[std::size_t(k == 0 ? c.owner : c.co_owners[k - 1])];
        if (df.kind == Difference::nowhere) return false;
        if (df.kind != Difference::plane) continue;
        const int s = box_sign(c.poly.bbox, d.planes.oriented(df.h));
        if (s > 0) return false;
        if (s < 0 && k < 32) in |= KnownInside(1) << k;
      }
      return true;
    };
    const std::size_t nb = (d.cells.size() + kBlock - 1) / kBlock;
    if (threads <= 1 || nb < 2) {  // one pass (the same candidates as the rounds below)
      CGAL::Protect_FPU_rounding<true> guard;
      for (std::size_t ci = 0; ci < d.cells.size(); ++ci) {
        const DiagramCell& c = d.cells[ci];
        KnownInside in = 0;
        if (!omega_filter(c.poly.bbox, in)) continue;
        intern_owners(c);
        if (!owner_filter(c, in)) continue;
        candidates.push_back(ci);
        known.push_back(in);
      }
    } else {
      std::vector<std::vector<std::pair<std::size_t, KnownInside>>> pre(nb);
      // Per block, the owners of its passing cells whose difference is not interned yet, in
      // the order the one-pass loop meets them (each once per block): interning them block
      // after block interns the same planes in the same order as that loop, and the serial
      // part no longer walks every passing cell (100 oblique sections: ~10% of the diagram).
      std::vector<std::vector<int>> new_owners(nb);
      // One stamp per block, never reused in the process: the thread-local `seen` below
      // outlives this insertion and this diagram, so a block's stamp must differ from every
      // earlier block's (a repeated stamp would skip an owner's difference, left stale).
      static std::atomic<std::uint64_t> stamps_used{0};
      const std::uint64_t stamp_base = stamps_used.fetch_add(nb);
      parallel_for(nb, threads, [&](std::size_t b) {
        CGAL::Protect_FPU_rounding<true> guard;
        thread_local std::vector<std::uint64_t> seen;  // owner -> stamp of the block that listed it
        if (seen.size() < np) seen.resize(np, 0);
        const std::uint64_t stamp = stamp_base + b + 1;
        auto note = [&](int g) {
          if (diff_piece[std::size_t(g)] == ip.index || seen[std::size_t(g)] == stamp) return;
          seen[std::size_t(g)] = stamp;
          new_owners[b].push_back(g);
        };
        for (std::size_t ci = b * kBlock, e = std::min(d.cells.size(), (b + 1) * kBlock); ci < e; ++ci) {
          KnownInside in = 0;
          if (!omega_filter(d.cells[ci].poly.bbox, in)) continue;
          pre[b].emplace_back(ci, in);
          note(d.cells[ci].owner);
          for (int g : d.cells[ci].co_owners) note(g);
        }
      });
      {
        CGAL::Protect_FPU_rounding<true> guard;  // (as in the one-pass loop)
        for (const auto& blk : new_owners)
          for (int g : blk) difference(ip.index, g);
      }
      std::vector<std::size_t> starts(nb + 1, 0);
      for (std::size_t b = 0; b < nb; ++b) starts[b + 1] = starts[b] + pre[b].size();
      std::vector<char> keep(starts[nb], 0);
      std::vector<KnownInside> in_all(starts[nb], 0);
      parallel_for(nb, threads, [&](std::size_t b) {
        CGAL::Protect_FPU_rounding<true> guard;
        for (std::size_t j = 0; j < pre[b].size(); ++j) {
          KnownInside in = pre[b][j].second;
          keep[starts[b] + j] = owner_filter(d.cells[pre[b][j].first], in);
          in_all[starts[b] + j] = in;
        }
      });
      for (std::size_t b = 0; b < nb; ++b)
        for (std::size_t j = 0; j < pre[b].size(); ++j)
          if (keep[starts[b] + j]) {
            candidates.push_back(pre[b][j].first);
            known.push_back(in_all[starts[b] + j]);
          }
    }
    if (candidates.empty()) return;

    // Each candidate is a distinct cell and insert_into reads no other: its slot is updated
    // on the pool (a join adds the owner, a replace moves the first part in, releasing the
    // old polyhedron there); only the appended parts wait for the serial loop below.
    std::vector<Insertion> out(candidates.size());
    parallel_for(candidates.size(), threads, [&](std::size_t k) {
      DiagramCell& c = d.cells[candidates[k]];
      out[k] = insert_into(c, ip, diff_of, known[k], d.planes,
                           [&](const ConvexPolyhedron& p) { return uniform_piece_label(p, piece, images); });
      if (out[k].kind == Insertion::join) add_owner(c, ip.index);
      else if (out[k].kind == Insertion::replace) c = std::move(out[k].parts[0]);
    });

    // A changed cell's first part took its slot (above); the others are appended in
    // candidate order (deterministic, independent of `threads`). No copy of the cells. (A
    // join leaves the geometry unchanged, so a merge check against the old neighbours still
    // holds; new cells of the same owners are unchecked and will be tried.)
    for (std::size_t k = 0; k < candidates.size(); ++k)
      if (out[k].kind == Insertion::replace) {
        std::vector<DiagramCell>& parts = out[k].parts;
        for (std::size_t j = 1; j < parts.size(); ++j) d.cells.push_back(std::move(parts[j]));
      }
  };

  // The insertion order (internal/insertion_order.h): the box faces after the first, then
  // each section's pieces in index order, the sections in `section_order`.
  PiecesBySection by_section = pieces_by_section(pieces);
  if (section_order.empty()) section_order = section_insertion_order(pieces, by_section, images);
  std::vector<std::size_t> order;
  order.reserve(np);
  {
    for (std::size_t pi = 1; pi < np; ++pi)
      if (pieces[pi].section < 0) order.push_back(pi);
    for (int s : section_order) {
      const auto it = by_section.find(s);
      XSECT_CHECK(it != by_section.end(), "section order: section " + std::to_string(s) + " has no pieces or is listed twice");
      for (std::size_t pi : it->second)
        if (pi != 0) order.push_back(pi);  // piece 0 (a box face in production) is the start cell
      by_section.erase(it);
    }
    XSECT_CHECK(by_section.empty(), "section order: " + std::to_string(by_section.size()) + " sections not listed");
  }
  // Merging (internal/cell_merge.h) after every section's pieces, and whenever the count
  // has grown by half since the last merge, so the peak cell count drops too: same-owner
  // neighbours with a convex union become one cell (insertion splits cells, never joins).
  // Cells merged away stay in `cells` as dead cells (no faces, an empty box: every filter
  // above rejects them) until they are a third of it (merge_cells): moving the live cells
  // down after every pass was a serial pass over all of them (100 oblique sections: ~1 s).
  std::size_t dead = 0;
  std::size_t merged_count = d.cells.size();
  for (std::size_t k = 0; k < order.size(); ++k) {
    const std::size_t pi = order[k];
    progress("diagram", double(k + 1) / double(np));
    insert_piece(pi);
    const bool last = k + 1 == order.size();
    const bool section_done = last || pieces[order[k + 1]].section != pieces[pi].section;
    if (section_done || 2 * (d.cells.size() - dead) > 3 * merged_count) {
      // Passes that merge less than 1% of the cells are left to the next call (each pass
      // scans every cell's faces); the last call runs to the end.
      const MergeStats ms = merge_cells(d.cells, box_poly, d.planes, threads, 16,
                                        last ? 1 : std::max<std::size_t>(1, (d.cells.size() - dead) / 100), &dead);
      d.merges += ms.merges;
      merged_count = d.cells.size() - dead;
    }
  }
  remove_dead_cells(d.cells);
  progress("diagram", 1.0);
  return d;
}

}  // namespace xsect::core::internal
