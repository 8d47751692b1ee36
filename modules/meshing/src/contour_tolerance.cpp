#include "xsect/meshing/contour_tolerance.h"

#include <algorithm>
#include <cmath>
#include <set>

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

ContourWalk walk_contour_edge(const Point3& P, const Point3& Q, double tol, std::vector<std::int32_t> starts,
                              std::int32_t end, const std::function<Point3(std::int32_t)>& position,
                              const std::function<void(std::int32_t, std::vector<std::int32_t>&)>& neighbours) {
  const Point3 d = Q - P;
  const double len = norm(d);
  ContourWalk out;
  if (len == 0) {
    out.covered = true;
    return out;
  }
  const Point3 dir = (1.0 / len) * d;
  auto param = [&](std::int32_t v, double& t) {
    const Point3 w = position(v) - P;
    t = dot(w, dir);
    return norm(w - t * dir) <= tol && t >= -tol && t <= len + tol;
  };
  std::set<std::int32_t> seen(starts.begin(), starts.end());
  std::vector<std::int32_t> stack = std::move(starts), nb;
  while (!stack.empty()) {
    const std::int32_t v = stack.back();
    stack.pop_back();
    double tv;
    param(v, tv);
    nb.clear();
    neighbours(v, nb);
    for (std::int32_t w : nb) {
      double tw;
      // "Further along" at the output precision: distinct exact vertices on the contour
      // closer together than it (e.g. where two planes 1e-16 apart cross the contour) can
      // round to the same or swapped positions along the segment.
      if (w == v || !param(w, tw) || tw < tv - tol) continue;
      // Any vertex at Q counts (within tol): exact vertices closer together than the output
      // precision stay distinct mesh vertices, and `end` is just one of them. Tested before
      // `seen`: on an edge shorter than tol the vertices at Q are starts too (they lie
      // within tol of P), and the mesh edge from P's vertex to Q's covers it.
      if (w == end || norm(position(w) - Q) <= tol) {
        out.covered = true;
        return out;
      }
      if (seen.count(w)) continue;
      seen.insert(w);
      out.reached = std::max(out.reached, tw);
      stack.push_back(w);
    }
  }
  return out;
}

}  // namespace xsect::meshing
