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

/// Groups the regions by (oriented plane, front, back) and merges each group into
/// polygons with holes (edges between regions of a group cancel, also across T-junctions),
/// welds the boundary end points on exact coordinates, inserts every welded point that lies
/// strictly inside a boundary segment into it (no T-junctions), triangulates each group
/// with an exact constrained Delaunay triangulation in the plane's projection (inside by
/// nesting level): the exact mesh, still exact.
/// Edges of a group lying on one of `keep_planes[id]` (id = the group's plane; the planes of
/// the sections whose image prisms lie on that plane: a wall over a contour edge of section
/// Q crosses Q's plane exactly on that contour edge) are kept as constraints even where
/// they separate two regions of the group, so every contour edge stays in the mesh,
/// whichever pieces own the cells on either side. `contour_vertices` (the input contour
/// vertices, exact) are inserted like T-junction points into every boundary or kept segment
/// that contains them strictly: an input vertex inside a straight contour run (dropped by
/// the convex decomposition of the image) is still a mesh vertex; points on no segment are
/// not added. `contour_ring_ends` (optional) closes them into rings (internal/pieces.h,
/// ExtendedImage::contour_ring_ends): the mesh edges on each input contour edge are then
/// listed in ExactMesh::contour_edges (for the rounding's repair, which must keep them).
/// Triangles are oriented back -> front (InterfaceMesh convention).
/// Arithmetic: every region vertex is held in homogeneous integer coordinates from three
/// planes through it (the region's plane and its two edges' planes: four 3x3 determinants
/// of the table's integer coefficients); line keys, parameters along lines, welding,
/// T-junction tests and the CDT's predicates are interval filters, then integer
/// cross-multiplication: no rational number (no gcd) is formed, and no lazy point is
/// evaluated exactly. ExactMesh::doubles is filled (truncated, as CGAL::to_double of the
/// exact values), so the rounding does not evaluate them either.
/// Cost: O(E log E) per group for the union (E region edges), O(V log V) welding, a uniform
/// grid for the T-junction search (exact tests on candidates), O(n log n) CDT per group.
/// Limitation: a group whose boundaries cross (never for a valid overlay) is an
/// InternalError. Vertices of other surfaces touching a group's interior are not inserted.
ExactMesh conform_exact(const std::vector<InterfaceRegion>& regions, const PlaneTable& planes,
                        int threads, const Progress& progress,
                        const std::vector<std::vector<const K::Plane_3*>>& keep_planes = {},
                        const std::vector<K::Point_3>& contour_vertices = {},
                        const std::vector<std::size_t>& contour_ring_ends = {});

/// conform_exact, then round_exact_mesh (rounding.h).
meshing::InterfaceMesh conform_mesh(const std::vector<InterfaceRegion>& regions,
                                    const PlaneTable& planes, int threads,
                                    const Progress& progress, RoundingReport* report = nullptr,
                                    const std::vector<std::vector<const K::Plane_3*>>& keep_planes = {},
                                    const std::vector<K::Point_3>& contour_vertices = {},
                                    const std::vector<std::size_t>& contour_ring_ends = {});

}  // namespace xsect::core::internal
