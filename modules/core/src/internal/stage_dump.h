#pragma once
// PRIVATE to xsect::core. Display geometry of the stages (xsect/core/stages.h): exact
// cells, pieces and regions rounded to double for pictures only.
#include <vector>

#include "internal/diagram_build.h"
#include "internal/interfaces_overlay.h"
#include "xsect/meshing/polygon_soup.h"

namespace xsect::core::internal {

/// The front {tau = time} of every piece of an input section (box faces skipped): one
/// convex polygon per piece whose Ω it crosses, normal towards larger tau. Cost: per piece
/// one exact clip of the box by Ω's bounds and one by the time plane.
meshing::PolygonSoup dump_fronts(const std::vector<Piece>& pieces, const Box3& box, double time);

/// Faces of every cell of `d` ("cell", "owner", "piece"; "label" when `with_label`).
meshing::PolygonSoup dump_cells(const Diagram& d, const std::vector<Piece>& pieces,
                                bool with_label);

/// The interface regions ("region", "label_front", "label_back", "owner").
meshing::PolygonSoup dump_regions(const std::vector<InterfaceRegion>& regions);

}  // namespace xsect::core::internal
