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
/// (box faces, sections without an image) get their piece's `label`. A cell whose label
/// the diagram already knows (DiagramCell::uniform >= 0) takes it without any test.
/// \pre each image covers its section's box cross-section D and every cell owned by that
///      section's pieces projects into D (true for build_pieces output).
/// Cost: O(C · candidates) exact side tests (filtered); exact clipping only where labels
/// differ. Parallel over cells on `threads`; the result does not depend on it.
void split_label_cells(Diagram& d, const std::vector<Piece>& pieces,
                       const std::vector<ExtendedImage>& images, int threads);

/// The label `im` gives to the foot of every point of `p` if all image polygons whose (s, t)
/// bounding box meets p's projected interval bounding box carry one label; -1 otherwise
/// (several labels, or no polygon). Conservative: -1 never claims more than it knows.
/// `candidates` (optional) receives those polygons. O(#vertices + candidates), no exact work.
std::int32_t uniform_image_label(const ConvexPolyhedron& p, const ExtendedImage& im,
                                 std::vector<int>* candidates = nullptr);

/// The label piece `pc` carries on all of `p`: uniform_image_label over its section's
/// image, or the piece's own label if its section has no image (box faces).
std::int32_t uniform_piece_label(const ConvexPolyhedron& p, const Piece& pc,
                                 const std::vector<ExtendedImage>& images);

}  // namespace xsect::core::internal
