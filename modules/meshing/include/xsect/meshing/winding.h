#pragma once
/// xsect::meshing — exact winding numbers of a closed oriented triangle set, counted along
/// rays (the validator's nesting and overlap rule, docs/output.md). CGAL (Epeck) stays in
/// the .cpp.
#include <cstddef>
#include <cstdint>
#include <limits>
#include <vector>

#include "xsect/meshing/interface_mesh.h"

namespace xsect::meshing {

/// The point just in front of the centroid q = (a + b + c) / 3 of a triangle: q + d·n for an
/// infinitesimal d > 0, n = (b - a) x (c - a).
struct WindingQuery {
  Point3 a, b, c;
  std::int32_t skip = -1;  ///< a triangle of the counted set not counted (the one q is on), or -1
};

/// Returned for a query whose triangle is degenerate (collinear corners), or whose ray
/// starts on a counted triangle it would cross (its centroid lies on that triangle).
inline constexpr std::int64_t kWindingUndecided = std::numeric_limits<std::int64_t>::min();

/// Per query, the winding number of the triangles `tris` (over `v`; oriented, normals
/// (b - a) x (c - a) pointing out) just in front of the query's triangle: the number of
/// triangles a ray from q toward the triangle's front leaves through (ray direction . normal
/// > 0) minus the number it enters through. For a closed, oriented set it is the winding
/// number there (1 inside a positively oriented closed surface, 0 outside). Exact: q is the
/// exact centroid (CGAL Epeck), the ray runs along the coordinate axis of the largest normal
/// component, and q is perturbed symbolically across the ray (simulation of simplicity) so
/// the ray meets no vertex or edge; no tolerance. Candidate triangles come from
/// CGAL::box_intersection_d between the rays' and the triangles' bounding boxes:
/// O((T + Q) log(T + Q) + K) for K candidate pairs, each decided by 3 planar orientations and
/// one spatial one.
/// \pre no query centroid lies on a counted triangle (e.g. on no triangle but `skip` when no
/// two triangles intersect); where one does, the result is kWindingUndecided when the ray
/// detects it and meaningless otherwise (e.g. a centroid on an edge parallel to the ray).
std::vector<std::int64_t> winding_in_front(const std::vector<Point3>& v, const std::vector<Tri>& tris,
                                           const std::vector<WindingQuery>& queries);

/// A break of the winding rule: just in front of interface triangle `triangle`, the winding
/// number of label `label`'s surface is `winding` (kWindingUndecided: could not be decided),
/// not `expected` (1 when `label` is the triangle's front label, else 0).
struct WindingViolation {
  std::size_t triangle = 0;
  Label label = 0;
  std::int64_t winding = 0, expected = 0;
};

/// The winding rule of a labelled interface mesh (docs/output.md "Volume and the winding
/// rule"): just in front of every triangle t, the winding number of the surface of every
/// label M in `labels` is 1 for M = label_front[t] and 0 for every other M. Checked on one
/// sample triangle per sheet (triangles joined across edges of exactly two triangles, whose
/// sides are one region each, so the sample decides the sheet), by winding_in_front; a
/// sample apart from M's bounding box is outside M (0) and not queried. Violations in order
/// of label (as given), then sheet (by first triangle).
/// \pre no degenerate or intersecting triangles (no sample point lies on another triangle);
/// every label in `labels` has a closed, oriented surface.
/// Cost: O(T log T) for the sheets, plus per label O((T_M + S) log(T_M + S) + K).
std::vector<WindingViolation> winding_violations(const InterfaceMesh& m, const std::vector<Label>& labels);

}  // namespace xsect::meshing
