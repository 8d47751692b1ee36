#pragma once
/// xsect::meshing — exact geometric defects of a triangle soup on its double coordinates:
/// zero-area triangles and pairs of triangles that meet other than in a shared vertex or a
/// shared edge. Shared by the validator (xsect::eval) and the rounding repair of the core,
/// so both judge a mesh by the same predicates. CGAL (Epeck) stays inside the .cpp.
#include <cstddef>
#include <utility>
#include <vector>

#include "xsect/meshing/interface_mesh.h"

namespace xsect::meshing {

struct SoupDefects {
  /// Per triangle: two equal corners (after identifying vertices with equal coordinates) or
  /// three collinear corners (exact).
  std::vector<char> degenerate;
  /// Pairs (i < j, sorted) of non-degenerate triangles meeting improperly: anything beyond
  /// their common vertices / common edge, coplanar overlap across a shared edge, or the same
  /// triangle twice. Exact predicates on the doubles.
  std::vector<std::pair<std::size_t, std::size_t>> intersecting;
};

/// Vertices with equal coordinates count as one (a soup need not be welded). Candidate pairs
/// come from CGAL::box_self_intersection_d on the triangles' bounding boxes, each decided by
/// exact predicates. O(T log T + K) for K candidate pairs.
/// \pre every index of `t` is a valid index of `v`.
SoupDefects find_soup_defects(const std::vector<Point3>& v, const std::vector<Tri>& t);

}  // namespace xsect::meshing
