#pragma once
// PRIVATE to xsect::core. The conforming interface mesh (DESIGN.md §3 step 5).
#include <vector>

#include "internal/interfaces_overlay.h"
#include "xsect/meshing/interface_mesh.h"

namespace xsect::core::internal {

/// Welds the region vertices on exact coordinates, inserts every vertex that lies in the
/// interior of a region edge into that edge (no T-junctions), triangulates every region
/// (Delaunay of its boundary vertices in the projection along the dominant normal axis;
/// exact, no Steiner points) and only then converts to double.
/// Triangles are oriented back -> front (InterfaceMesh convention).
/// Cost: O(V log V) welding, a uniform grid for the T-junction search (exact collinearity
/// tests only on candidates near the edge), O(n log n) per region of n vertices.
meshing::InterfaceMesh conform_mesh(const std::vector<InterfaceRegion>& regions,
                                    const PlaneTable& planes, int threads,
                                    const Progress& progress);

}  // namespace xsect::core::internal
