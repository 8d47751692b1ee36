#pragma once
// PRIVATE to xsect::core. The exact conforming mesh and its conversion to doubles
// (DESIGN.md §3 step 5, last part; docs/core.md "rounding").
#include <cstddef>
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "internal/pieces.h"
#include "xsect/meshing/interface_mesh.h"

namespace xsect::core::internal {

/// One planar group of the exact conforming mesh: its triangles are counter-clockwise
/// around the normal of `plane`, which points from `back` into `front`.
struct ExactGroup {
  K::Plane_3 plane;
  std::int32_t front = 0, back = 0, owner = 0;
  std::vector<meshing::Tri> tris;  ///< indices into ExactMesh::points
};

/// The welded, triangulated interface complex before rounding: exact points (each distinct)
/// and planar groups. Every label's triangles form a closed, oriented surface, no two
/// triangles intersect improperly (the exact complex is valid).
struct ExactMesh {
  std::vector<K::Point_3> points;
  std::vector<ExactGroup> groups;
  /// Per point: 1 if it is an input contour vertex (the repair never collapses it away).
  /// Empty = none known.
  std::vector<char> contour;
  /// The mesh edges on input contour edges, as (point, point, input contour edge number):
  /// consecutive along each input edge (the repair never removes or bends them). Empty =
  /// none known.
  std::vector<std::array<int, 3>> contour_edges;
  /// Per point (or empty): its coordinates as CGAL::to_double of the exact values gives
  /// them (truncated, mpq_get_d), when the producer knows them without the lazy exact
  /// evaluation (conform_exact computes them from homogeneous integers, no gcd).
  std::vector<std::array<double, 3>> doubles;
};

/// What the rounding to double did (no tolerance anywhere).
struct RoundingReport {
  std::size_t merged_vertices = 0;   ///< exact vertices sharing one output vertex
  std::size_t repairs = 0;           ///< local exact repairs on the doubles
  double max_collapse = 0;           ///< longest edge collapsed by a repair (mm, rounded)
  std::vector<std::string> defects;  ///< what is left invalid on the doubles (one line each)
};

/// Converts `m` to doubles (nearest) and repairs what the rounding broke. Triangles are
/// oriented back -> front (InterfaceMesh convention); owner = the group's owner. `threads`:
/// the full-mesh defect searches (box search and exact tests, in slabs) and the orientation
/// tests run on the pool (same result). Where the repair leaves defects it runs once more
/// with edge insertions tried as trials before collapses, and the run that leaves fewer
/// defects is returned (its report in `report`).
meshing::InterfaceMesh round_exact_mesh(const ExactMesh& m, RoundingReport& report, int threads = 1);

}  // namespace xsect::core::internal
