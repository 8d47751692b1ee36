// xsect::meshing exact volume signs: interval sums, exact rationals where undecided.
// CGAL's Interval_nt / Exact_rational rather than Epeck's lazy numbers on purpose: a lazy
// sum keeps every partial sum as a node of one expression chain (see the header).
#include "xsect/meshing/volume_sign.h"

#include <CGAL/Exact_rational.h>
#include <CGAL/Interval_nt.h>

#include <algorithm>

namespace xsect::meshing {

namespace {

template <class N>
N det(const Point3& a, const Point3& b, const Point3& c) {
  return N(a.x) * (N(b.y) * N(c.z) - N(b.z) * N(c.y)) - N(a.y) * (N(b.x) * N(c.z) - N(b.z) * N(c.x)) +
         N(a.z) * (N(b.x) * N(c.y) - N(b.y) * N(c.x));
}

}  // namespace

std::vector<int> volume_signs(const std::vector<Point3>& p, const std::vector<Tri>& triangles,
                              const std::vector<VolumeTerm>& terms, std::size_t groups) {
  std::vector<int> sign(groups, 0);
  std::vector<char> undecided(groups, 0);
  {
    using I = CGAL::Interval_nt_advanced;  // needs rounding toward +inf: the guard below
    CGAL::Protect_FPU_rounding<true> guard;
    std::vector<I> vol(groups, I(0));
    I d(0);
    std::int32_t last = -1;  // consecutive terms of one triangle share its determinant
    for (const VolumeTerm& u : terms) {
      if (u.triangle != last) {
        const Tri& t = triangles[std::size_t(u.triangle)];
        d = det<I>(p[std::size_t(t[0])], p[std::size_t(t[1])], p[std::size_t(t[2])]);
        last = u.triangle;
      }
      vol[std::size_t(u.group)] += u.orientation > 0 ? d : -d;
    }
    for (std::size_t g = 0; g < groups; ++g) {
      if (vol[g].inf() > 0) sign[g] = 1;
      else if (vol[g].sup() < 0) sign[g] = -1;
      else undecided[g] = 1;
    }
  }
  if (std::find(undecided.begin(), undecided.end(), 1) == undecided.end()) return sign;
  using Q = CGAL::Exact_rational;
  std::vector<Q> ex(groups, Q(0));
  for (const VolumeTerm& u : terms) {
    if (!undecided[std::size_t(u.group)]) continue;
    const Tri& t = triangles[std::size_t(u.triangle)];
    const Q d = det<Q>(p[std::size_t(t[0])], p[std::size_t(t[1])], p[std::size_t(t[2])]);
    if (u.orientation > 0) ex[std::size_t(u.group)] += d;
    else ex[std::size_t(u.group)] -= d;
  }
  for (std::size_t g = 0; g < groups; ++g)
    if (undecided[g]) sign[g] = static_cast<int>(CGAL::sign(ex[g]));
  return sign;
}

int volume_sign(const std::vector<Point3>& p, const std::vector<Tri>& triangles) {
  std::vector<VolumeTerm> terms(triangles.size());
  for (std::size_t t = 0; t < triangles.size(); ++t) terms[t].triangle = static_cast<std::int32_t>(t);
  return volume_signs(p, triangles, terms, 1)[0];
}

}  // namespace xsect::meshing
