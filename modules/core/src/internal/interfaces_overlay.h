#pragma once
// PRIVATE to xsect::core. Interfaces between labels (DESIGN.md §3 step 4): the cell faces
// grouped by supporting plane, overlaid from both sides, kept where the labels differ.
#include <cstddef>
#include <vector>

#include "internal/diagram_build.h"

namespace xsect::core::internal {

/// One planar convex interface region. Its loop is counter-clockwise around the normal of
/// `plane`, which points from the `back` label into the `front` label.
struct InterfaceRegion {
  std::vector<K::Point_3> loop;
  /// Plane id (of the table) of each loop edge's line: edge k (loop[k] -> loop[k+1]) lies on
  /// plane edge[k], so edges of one group with the same id are on one line. Empty = unknown.
  std::vector<int> edge;
  OrientedPlane plane;
  std::int32_t front = 0, back = 0;
  std::int32_t owner = 0;  ///< section of the back cell's piece, or of the front cell's if the back cell has co-owners (box faces -1..-6); informational
};

/// Overlays, on every plane, the faces of the cells below it with those above it (exact
/// convex polygon intersection; every new vertex is computed from three planes) and emits
/// the parts whose labels differ; faces on the box boundary face label 0 outside.
/// `overlays` receives the number of planes on which an overlay was computed.
/// Cost: per plane, for each label L of the side with fewer labels, a box intersection of
/// that side's faces of label L with the other side's faces of other labels (CGAL
/// box_intersection_d, O((n + k) log n) for n faces and k overlapping pairs), exact clipping
/// on the overlapping pairs. Faces are collected and planes processed in parallel; output
/// order is deterministic (that of the pairs in (below, above) index order).
std::vector<InterfaceRegion> compute_interfaces(const Diagram& d, const std::vector<Piece>& pieces,
                                                int threads, std::size_t* overlays,
                                                const Progress& progress);

}  // namespace xsect::core::internal
