#pragma once
/// xsect::meshing — the one distance within which a mesh vertex counts as lying on an input
/// contour: a fixed fraction of the diagonal of all mesh vertices and contour points (world).
/// The validator's interpolation check uses it, and fairing fixes every vertex that close to
/// a known region, so both judge "on the contour" identically.
#include <cstdint>
#include <functional>
#include <optional>
#include <vector>

#include "xsect/meshing/interface_mesh.h"
#include "xsect/sections/section_set.h"

namespace xsect::meshing {

/// The fraction of the diagonal (docs/output.md, interpolation check).
constexpr double kContourMatchRelative = 1e-9;

/// What walk_contour_edge found: covered, and how far along P -> Q (mm) it got.
struct ContourWalk {
  bool covered = false;
  double reached = 0;
};

/// The interpolation check's coverage walk for one contour edge P -> Q: from the vertices
/// `starts` (at P), along mesh edges (`neighbours(v, out)` appends v's neighbours) to
/// vertices within `tol` of the segment, never backwards by more than `tol`, until a vertex
/// `end` or one within `tol` of Q (also when it is one of `starts`: an edge shorter than
/// `tol` is covered by a mesh edge between its ends). `position(v)` gives a vertex's coordinates. Shared by the
/// validator (eval) and the rounding's repair (core), so both judge coverage identically.
/// Cost: O(edges visited), each vertex once.
ContourWalk walk_contour_edge(const Point3& P, const Point3& Q, double tol, std::vector<std::int32_t> starts,
                              std::int32_t end, const std::function<Point3(std::int32_t)>& position,
                              const std::function<void(std::int32_t, std::vector<std::int32_t>&)>& neighbours);

/// Diagonal of the bounding box of `m`'s vertices and every region ring point of `s` mapped
/// to the world; nullopt when there is no point at all. O(V + contour points).
std::optional<double> contour_bbox_diagonal(const InterfaceMesh& m, const sections::SectionSet& s);

}  // namespace xsect::meshing
