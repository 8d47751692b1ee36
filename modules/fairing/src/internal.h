#pragma once
// Private to xsect::fairing: the CGAL-backed piece behind plain types.
//  - constraints.cpp (Epeck + interval filter): which vertices lie on a section's known
//    region, and on which side of every section plane a point lies.
// The validity guard (degenerate / improperly intersecting triangles among those that moved)
// is meshing::find_soup_defects_of, the validator's predicate.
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

}  // namespace xsect::fairing::detail
