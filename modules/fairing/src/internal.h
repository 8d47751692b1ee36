#pragma once
// Private to xsect::fairing: the two CGAL-backed pieces behind plain types.
//  - constraints.cpp (Epeck + interval filter): which vertices lie on a section's known
//    region, and on which side of every section plane a point lies;
//  - guard.cpp (exact predicates on doubles): degenerate / improperly intersecting
//    triangles among those that moved.
#include <cstdint>
#include <utility>
#include <vector>

#include "xsect/meshing/interface_mesh.h"
#include "xsect/sections/section_set.h"

namespace xsect::fairing::detail {

/// Per vertex: may the exact point it was rounded from lie on the closed known region of
/// some section (see classify_vertices in fair.h)? The point is taken as the box
/// p ± (1 ulp + `slack_mm`) per coordinate. O(V·S) filtered exact tests.
std::vector<char> on_known_regions(const std::vector<Point3>& p, const sections::SectionSet& s,
                                   double slack_mm);

/// Exact side (-1, 0, +1) of p with respect to the plane of every section: sign of
/// (p - o)·(u × v), interval-filtered, Epeck when the filter fails. Appends S values.
void section_sides(const Point3& p, const sections::SectionSet& s, std::vector<std::int8_t>& out);

/// Triangles (by index) that are degenerate (pair (t, t)) or meet another triangle other
/// than in shared vertices/edges (pair (t, u)), for every t in `candidates` (u any).
/// Exact predicates on the double coordinates. O(T log T + pairs).
std::vector<std::pair<std::int32_t, std::int32_t>> find_violations(
    const std::vector<Point3>& p, const std::vector<meshing::Tri>& t,
    const std::vector<std::int32_t>& candidates);

}  // namespace xsect::fairing::detail
