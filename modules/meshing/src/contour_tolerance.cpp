#include "xsect/meshing/contour_tolerance.h"

#include <algorithm>
#include <cmath>

namespace xsect::meshing {

std::optional<double> contour_bbox_diagonal(const InterfaceMesh& m, const sections::SectionSet& s) {
  Point3 lo{HUGE_VAL, HUGE_VAL, HUGE_VAL}, hi{-HUGE_VAL, -HUGE_VAL, -HUGE_VAL};
  auto grow = [&](const Point3& p) {
    lo = {std::min(lo.x, p.x), std::min(lo.y, p.y), std::min(lo.z, p.z)};
    hi = {std::max(hi.x, p.x), std::max(hi.y, p.y), std::max(hi.z, p.z)};
  };
  for (const Point3& p : m.vertices) grow(p);
  for (const auto& sec : s.sections)
    for (const auto& r : sec.regions) {
      for (const auto& p : r.shape.outer) grow(sec.to_world(p));
      for (const auto& h : r.shape.holes)
        for (const auto& p : h) grow(sec.to_world(p));
    }
  if (!(hi.x >= lo.x)) return std::nullopt;
  return norm(hi - lo);
}

}  // namespace xsect::meshing
