#pragma once
// PRIVATE to xsect::core. Label cells (DESIGN.md §3 step 3).
#include <cstddef>
#include <vector>

#include "internal/diagram_build.h"

namespace xsect::core::internal {

/// Replaces every cell of `d` owned by a piece of a section with an ExtendedImage by the
/// parts of the cell inside the prisms (along the section normal) over the image polygons
/// whose (s, t) bounding box meets the cell's projection; each part gets that polygon's
/// label. A cell whose candidate polygons all share one label is not split, nor is one whose
/// exact parts all do (so the result does not depend on how tight the interval boxes of
/// the candidate filter are, i.e. on earlier exact evaluations). Other cells
/// (box faces, sections without an image) get their piece's `label`.
/// \pre each image covers its section's box cross-section D and every cell owned by that
///      section's pieces projects into D (true for build_pieces output).
/// Cost: O(C · candidates) exact side tests (filtered); exact clipping only where labels
/// differ. Parallel over cells on `threads`; the result does not depend on it.
void split_label_cells(Diagram& d, const std::vector<Piece>& pieces,
                       const std::vector<ExtendedImage>& images, int threads);

}  // namespace xsect::core::internal
