#pragma once
// PRIVATE to xsect::core. The conforming interface mesh (DESIGN.md §3 step 5).
#include <cstddef>
#include <optional>
#include <string>
#include <vector>

#include "internal/interfaces_overlay.h"
#include "internal/rounding.h"
#include "xsect/meshing/interface_mesh.h"

namespace xsect::core::internal {

/// Groups the regions by (oriented plane, front, back, owner) and merges each group into
/// polygons with holes (edges between regions of a group cancel, also across T-junctions),
/// welds the boundary end points on exact coordinates, inserts every welded point that lies
/// strictly inside a boundary segment into it (no T-junctions), triangulates each group
/// with an exact constrained Delaunay triangulation in the plane's projection (inside by
/// nesting level): the exact mesh, still exact.
/// Edges of a group lying on its owner section's plane (`section_planes[owner]`: the input
/// contours live there) are kept as constraints even where they separate two regions of the
/// group, so every contour edge stays in the mesh. `contour_vertices` (the input contour
/// vertices, exact) are inserted like T-junction points into every boundary or kept segment
/// that contains them strictly: an input vertex inside a straight contour run (dropped by
/// the convex decomposition of the image) is still a mesh vertex; points on no segment are
/// not added.
/// Triangles are oriented back -> front (InterfaceMesh convention).
/// Cost: O(E log E) per group for the union (E region edges), O(V log V) welding, a uniform
/// grid for the T-junction search (exact tests on candidates), O(n log n) CDT per group.
/// Limitation: a group whose boundaries cross (never for a valid overlay) is an
/// InternalError. Vertices of other surfaces touching a group's interior are not inserted.
ExactMesh conform_exact(const std::vector<InterfaceRegion>& regions, const PlaneTable& planes,
                        int threads, const Progress& progress,
                        const std::vector<std::optional<K::Plane_3>>& section_planes = {},
                        const std::vector<K::Point_3>& contour_vertices = {});

/// conform_exact, then round_exact_mesh (rounding.h).
meshing::InterfaceMesh conform_mesh(const std::vector<InterfaceRegion>& regions,
                                    const PlaneTable& planes, int threads,
                                    const Progress& progress, RoundingReport* report = nullptr,
                                    const std::vector<std::optional<K::Plane_3>>& section_planes = {},
                                    const std::vector<K::Point_3>& contour_vertices = {});

}  // namespace xsect::core::internal
