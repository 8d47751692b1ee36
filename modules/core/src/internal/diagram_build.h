#pragma once
// PRIVATE to xsect::core. The exact minimization diagram of the fronts' affine pieces
// (DESIGN.md §3 step 2): a complex of convex cells covering the box, each owned by the
// piece whose arrival time is smallest there (earlier pieces win ties).
#include <cstddef>
#include <cstdint>
#include <vector>

#include <boost/container/small_vector.hpp>

#include "internal/pieces.h"
#include "internal/polyhedron_convex.h"
#include "xsect/common/progress.h"

namespace xsect::core::internal {

struct DiagramCell {
  ConvexPolyhedron poly;
  int owner = 0;  ///< index into the pieces (the lowest, if the cell has co-owners)
  std::int32_t label = 0;  ///< set by split_label_cells (the owner piece's label before)
  /// The label every owner carries on all of the cell, if the diagram knows it; -1: not
  /// known (the owner's image may change label inside the cell).
  std::int32_t uniform = -1;
  /// Envelope cells: further pieces whose fronts compete on this cell. The arrival time on
  /// the cell is the minimum of the affine times of `owner` and the co-owners, all defined
  /// on the whole cell and all carrying the label `uniform` on all of it, so the label is
  /// the same whichever wins and the cell is not split between them.
  /// (Inline up to 4: reading a heap array per cell was the first cache miss of the
  /// diagram's and the merge's per-cell scans, 100 oblique sections.)
  boost::container::small_vector<int, 4> co_owners;  ///< ascending
  /// Set by merge_cells: no merge with another such cell is possible (pairs of two checked
  /// cells are not tested again). New cells start unchecked.
  bool merge_checked = false;
};

struct Diagram {
  PlaneTable planes;
  std::vector<OrientedPlane> box_planes;  ///< outward, x-min, x-max, y-min, y-max, z-min, z-max
  std::vector<DiagramCell> cells;
  std::size_t pieces_used = 0;            ///< full-dimensional pieces inserted
  /// Per plane id: the sections with an image prism plane on it (sorted; filled by
  /// split_label_cells, for the contour edges conform_mesh keeps).
  std::vector<std::vector<int>> prism_sections;
  std::size_t merges = 0;                 ///< pairs of cells merged (cell_merge.h)
};

/// Builds the diagram by inserting `pieces` into the box (one cell owned by pieces[0]): the
/// other box faces, then the sections in `section_order` (every section with pieces once;
/// empty: section_insertion_order(), internal/insertion_order.h), each section's pieces in
/// index order. The diagram does not depend on the order as a point set: where two pieces
/// have the same arrival time on a full-dimensional region the lower index wins (DESIGN.md
/// §2, ties), and a cell's owners are kept as if inserted in index order (`owner` the lowest,
/// `co_owners` ascending); the cells (how the owners' regions are cut into convex parts)
/// do depend on it. Inserting piece (Ω, f) into a cell c owned by g replaces c by
/// c ∩ Ω ∩ {f < g} (owner f) and the parts clipped away on the way (owner g, a convex
/// decomposition of the rest of c); cells where that region is not full-dimensional stay
/// untouched. Cheap rejection first (bounding boxes, then an interval evaluation of Ω's
/// bounds and of the difference planes over the cell's box, then one exact side test per
/// plane over the cell's vertices). A changed cell's first part takes its slot in `cells`,
/// the other parts are appended.
/// Envelopes (docs/core.md, step 2): if every owner of c carries one label L on all of c
/// and f carries L on all of c ∩ Ω (tested on its section image in `images`,
/// conservatively), the winner region is not cut out: c ∩ Ω takes f as a co-owner (the
/// label is L whoever wins), so the diagram refines only where the label may change. A cell with co-owners g_i takes a
/// new piece where f < min g_i: the intersection of the halfspaces {f < g_i}, still convex.
/// Box faces (section < 0) never join (they cut the box into its six pyramids).
/// \pre pieces[0].bounds is empty (a box face: its Ω is the whole box).
/// After every section's pieces (and whenever the count grew by half) adjacent cells of one
/// owner whose union is convex are merged (merge_cells), which keeps the count and the
/// peak memory down; the diagram (owner at every point) does not change.
/// Per-cell work runs on `threads` threads of the pool (parallel_for); the result does not depend on it.
/// Cost: O(P · C) bounding-box and interval tests (~10 ns per cell) plus exact work on the
/// cells that pass them (docs/core-performance.md, "Diagram round").
Diagram build_diagram(const std::vector<Piece>& pieces, const std::vector<ExtendedImage>& images,
                      const Box3& box, int threads, const Progress& progress,
                      std::vector<int> section_order = {});

}  // namespace xsect::core::internal
