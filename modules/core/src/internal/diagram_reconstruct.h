#pragma once
// PRIVATE to xsect::core. The 3D stage on given pieces (DESIGN.md §3 steps 2–5): what
// reconstruct() runs after resolve_box() and build_pieces(). Separate so that tests can feed
// hand-made pieces.
#include <vector>

#include "internal/pieces.h"
#include "xsect/core/stages.h"

namespace xsect::core::internal {

/// Diagram -> label cells -> interfaces -> conforming mesh. Fills `out.interfaces` and the
/// stats pieces, diagram_cells, label_cells, overlays, output_vertices/triangles,
/// rounding_repairs/rounding_defects and the stage timings "diagram", "labels",
/// "interfaces", "conform" (appended to out.stats.stages).
/// \pre pieces as build_pieces() returns them: pieces[0] covers the box. `images` indexed
/// by section (may be empty: then every piece carries its own `label`).
/// `stages` (optional) receives the diagram cells, label cells and interface regions
/// (xsect/core/stages.h); their conversion is not counted in the stage timings.
/// `section_order`: build_diagram's insertion order (empty: its default; for tests).
void reconstruct_from_pieces(const std::vector<Piece>& pieces,
                             const std::vector<ExtendedImage>& images, const Box3& box,
                             const ReconstructOptions& opt, const Progress& progress,
                             Reconstruction& out, StageDump* stages = nullptr,
                             const std::vector<int>& section_order = {});
inline void reconstruct_from_pieces(const std::vector<Piece>& pieces, const Box3& box,
                                    const ReconstructOptions& opt, const Progress& progress,
                                    Reconstruction& out) {
  reconstruct_from_pieces(pieces, {}, box, opt, progress, out);
}

}  // namespace xsect::core::internal
