#pragma once
// PRIVATE to xsect::core. The exact minimization diagram of the fronts' affine pieces
// (DESIGN.md §3 step 2): a complex of convex cells covering the box, each owned by the
// piece whose arrival time is smallest there (earlier pieces win ties).
#include <cstddef>
#include <cstdint>
#include <vector>

#include "internal/pieces.h"
#include "internal/polyhedron_convex.h"
#include "xsect/common/progress.h"

namespace xsect::core::internal {

struct DiagramCell {
  ConvexPolyhedron poly;
  int owner = 0;  ///< index into the pieces
  std::int32_t label = 0;  ///< set by split_label_cells (the owner piece's label before)
  /// Set by merge_cells: no merge with another such cell is possible (pairs of two checked
  /// cells are not tested again). New cells start unchecked.
  bool merge_checked = false;
};

struct Diagram {
  PlaneTable planes;
  std::vector<OrientedPlane> box_planes;  ///< outward, x-min, x-max, y-min, y-max, z-min, z-max
  std::vector<DiagramCell> cells;
  std::size_t pieces_used = 0;            ///< full-dimensional pieces inserted
  std::size_t merges = 0;                 ///< pairs of cells merged (cell_merge.h)
};

/// Builds the diagram by inserting `pieces` in order into the box (one cell owned by
/// pieces[0]). Inserting piece (Ω, f) into a cell c owned by g replaces c by
/// c ∩ Ω ∩ {f < g} (owner f) and the parts clipped away on the way (owner g, a convex
/// decomposition of the rest of c); cells where that region is not full-dimensional stay
/// untouched. Cheap rejection first (bounding boxes, then one exact side test per plane
/// over the cell's vertices).
/// \pre pieces[0].bounds is empty (a box face: its Ω is the whole box).
/// After every section's pieces (and whenever the count grew by half) adjacent cells of one
/// owner whose union is convex are merged (merge_cells), which keeps the count and the
/// peak memory down; the diagram (owner at every point) does not change.
/// Per-cell work runs on `threads` std::threads; the result does not depend on it.
/// Cost: O(P · C) bounding-box tests plus exact work on the cells each piece touches.
Diagram build_diagram(const std::vector<Piece>& pieces, const Box3& box, int threads,
                      const Progress& progress);

}  // namespace xsect::core::internal
