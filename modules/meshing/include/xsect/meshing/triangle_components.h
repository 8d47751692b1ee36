#pragma once
/// xsect::meshing — edge-connected components of a triangle set (combinatorial, on vertex
/// indices; no geometry). One function for the validator's volume check, the label
/// statistics of report.json and the fairing's nesting guard.
#include <cstddef>
#include <cstdint>
#include <functional>
#include <vector>

#include "xsect/meshing/interface_mesh.h"

namespace xsect::meshing {

struct TriangleComponents {
  /// Component per triangle, numbered 0, 1, ... in the order of their first triangle (the
  /// component of triangle 0 is 0, the next new one met in index order is 1, ...).
  std::vector<std::int32_t> of;
  std::size_t count = 0;
};

/// The triangles around one undirected edge: indices into the triangle list, ascending.
using EdgeTriangles = std::vector<std::int32_t>;

/// Triangles sharing an undirected edge {a, b} (same two vertex indices, either direction)
/// are connected, also at non-manifold edges (3 or more triangles); with `joins`, the
/// triangles around an edge are connected only where joins(triangles around it) is true
/// (e.g. `size() == 2`: connected across manifold edges only). A triangle with a repeated
/// index is connected through its other edges only. O(T log T) (one sort of the 3T edge uses).
TriangleComponents triangle_components(const std::vector<Tri>& tris,
                                       const std::function<bool(const EdgeTriangles&)>& joins = {});

}  // namespace xsect::meshing
