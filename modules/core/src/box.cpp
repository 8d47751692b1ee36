// xsect::core::resolve_box — DESIGN.md §2 box rule.
// The only exact work here is the "plane passes exactly through the centroid" test, done
// with CGAL's exact rational type (no kernel instantiation: cheap to compile).
#include <CGAL/Exact_rational.h>
#include <CGAL/Interval_nt.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "xsect/common/errors.h"
#include "xsect/core/reconstruct.h"

namespace xsect::core {
namespace {

using Q = CGAL::Exact_rational;

template <class F>
void for_each_vertex(const sections::Section& sec, F&& f) {
  auto ring = [&](const Ring2& r) {
    for (const Point2& p : r) f(p);
  };
  auto poly = [&](const Polygon2WithHoles& p) {
    ring(p.outer);
    for (const auto& h : p.holes) ring(h);
  };
  for (const auto& r : sec.regions) poly(r.shape);
  if (sec.known)
    for (const auto& k : *sec.known) poly(k);
}

/// Exact centroid of a section's vertices in world coordinates: o + mean(x) u + mean(y) v,
/// evaluated in rationals from the input doubles. nullopt if the section has no vertex.
std::optional<std::array<Q, 3>> exact_centroid(const sections::Section& sec) {
  Q sx = 0, sy = 0;
  std::size_t n = 0;
  for_each_vertex(sec, [&](const Point2& p) {
    sx += Q(p.x);
    sy += Q(p.y);
    ++n;
  });
  if (n == 0) return std::nullopt;
  const Q mx = sx / Q(double(n)), my = sy / Q(double(n));
  return std::array<Q, 3>{Q(sec.origin.x) + mx * Q(sec.u.x) + my * Q(sec.v.x),
                          Q(sec.origin.y) + mx * Q(sec.u.y) + my * Q(sec.v.y),
                          Q(sec.origin.z) + mx * Q(sec.u.z) + my * Q(sec.v.z)};
}

/// Section normal, normalised once in double and then taken as exact (DESIGN §3).
Vector3 unit_normal(const sections::Section& sec) {
  Vector3 n = sec.normal();
  const double l = norm(n);
  return (1.0 / l) * n;
}

void check_finite_margin(double m) {
  if (!std::isfinite(m) || m < 0)
    throw InputError("", std::nullopt, "margin",
                     "margin must be a finite number >= 0 (got " + std::to_string(m) + ")",
                     "pass --margin MM with MM >= 0");
}

/// Typical section spacing d (DESIGN §2): median over sections of the distance from the
/// section's vertex centroid to the nearest other section plane that does not cut the
/// section's data: all of its vertices strictly on one side (exact test in rationals from
/// the input doubles; coplanar and crossing planes never count). 0 if undefined.
/// Cost O(S^2 · V_i) exact sign tests (filtered by a first-vertex early exit).
double typical_section_spacing_mm(const sections::SectionSet& s) {
  const std::size_t ns = s.sections.size();
  std::vector<Vector3> normals(ns);
  for (std::size_t j = 0; j < ns; ++j) normals[j] = unit_normal(s.sections[j]);
  std::vector<double> dists;
  using IA = CGAL::Interval_nt<false>;  // under the guard below
  struct Vertex {
    Point2 p;
    IA w[3];  ///< the world point, as intervals
  };
  std::vector<Vertex> verts;
  std::vector<char> cuts(ns);
  for (std::size_t i = 0; i < ns; ++i) {
    const sections::Section& si = s.sections[i];
    const auto c = exact_centroid(si);
    if (!c) continue;
    {
      // Which other planes cut (or touch) the section's data: the sign of h_j at its
      // vertices, an interval filter over the vertices' world points (computed once per
      // section, under one rounding-mode guard: per-operation protected intervals and per-pair
      // world points were ~1% of 100 oblique sections' run, serial), exact rationals only
      // when the filter cannot decide. The guard ends before any rational is rounded to a
      // double below.
      CGAL::Protect_FPU_rounding<true> guard;
      verts.clear();
      for_each_vertex(si, [&](const Point2& p) {
        Vertex v{p, {}};
        const double o[3] = {si.origin.x, si.origin.y, si.origin.z}, u[3] = {si.u.x, si.u.y, si.u.z},
                     w[3] = {si.v.x, si.v.y, si.v.z};
        for (int k = 0; k < 3; ++k) v.w[k] = IA(o[k]) + IA(p.x) * IA(u[k]) + IA(p.y) * IA(w[k]);
        verts.push_back(v);
      });
      for (std::size_t j = 0; j < ns; ++j) {
        cuts[j] = 1;
        if (j == i) continue;
        const auto& o = s.sections[j].origin;
        const Vector3& n = normals[j];
        // h_j at the world point of an in-plane vertex of section i, exactly.
        auto height = [&](const Point2& p) -> Q {  // Q, not an expression template
          const Q wx = Q(si.origin.x) + Q(p.x) * Q(si.u.x) + Q(p.y) * Q(si.v.x);
          const Q wy = Q(si.origin.y) + Q(p.x) * Q(si.u.y) + Q(p.y) * Q(si.v.y);
          const Q wz = Q(si.origin.z) + Q(p.x) * Q(si.u.z) + Q(p.y) * Q(si.v.z);
          return Q(n.x) * (wx - Q(o.x)) + Q(n.y) * (wy - Q(o.y)) + Q(n.z) * (wz - Q(o.z));
        };
        auto height_sign = [&](const Vertex& v) {
          const IA h = IA(n.x) * (v.w[0] - IA(o.x)) + IA(n.y) * (v.w[1] - IA(o.y)) + IA(n.z) * (v.w[2] - IA(o.z));
          if (h.inf() > 0) return CGAL::POSITIVE;
          if (h.sup() < 0) return CGAL::NEGATIVE;
          CGAL::Protect_FPU_rounding<true> nearest(CGAL_FE_TONEAREST);  // exact code: default mode
          return CGAL::sign(height(v.p));
        };
        CGAL::Sign side = CGAL::ZERO;
        bool cut = false;
        for (const Vertex& v : verts) {
          const CGAL::Sign sg = height_sign(v);
          if (sg == CGAL::ZERO || (side != CGAL::ZERO && sg != side)) {
            cut = true;
            break;
          }
          side = sg;
        }
        cuts[j] = cut;
      }
    }
    std::optional<double> best;
    for (std::size_t j = 0; j < ns; ++j) {
      if (cuts[j]) continue;  // the plane cuts (or touches) the section's data (or j == i)
      const auto& o = s.sections[j].origin;
      const Vector3& n = normals[j];
      const Q h = Q(n.x) * ((*c)[0] - Q(o.x)) + Q(n.y) * ((*c)[1] - Q(o.y)) +
                  Q(n.z) * ((*c)[2] - Q(o.z));
      const double d = std::abs(CGAL::to_double(h));
      if (!best || d < *best) best = d;
    }
    if (best) dists.push_back(*best);
  }
  if (dists.empty()) return 0;
  std::sort(dists.begin(), dists.end());
  const std::size_t m = dists.size();
  return m % 2 ? dists[m / 2] : 0.5 * (dists[m / 2 - 1] + dists[m / 2]);
}

}  // namespace

ResolvedBox resolve_box(const sections::SectionSet& s, const ReconstructOptions& opt) {
  ResolvedBox r;
  if (s.box) {
    const Box3& b = *s.box;
    if (!(b.min.x < b.max.x && b.min.y < b.max.y && b.min.z < b.max.z))
      throw InputError("", std::nullopt, "box", "box min must be < max on every axis",
                       "give box as {min:[x,y,z], max:[x,y,z]} with min < max");
    r.box = b;
    r.from_input = true;
    r.spacing_mm = typical_section_spacing_mm(s);
    return r;
  }
  constexpr double inf = std::numeric_limits<double>::infinity();
  Box3 bb{{inf, inf, inf}, {-inf, -inf, -inf}};
  std::size_t n = 0;
  for (const auto& sec : s.sections)
    for_each_vertex(sec, [&](const Point2& p) {
      const Point3 w = sec.to_world(p);
      bb.min = {std::min(bb.min.x, w.x), std::min(bb.min.y, w.y), std::min(bb.min.z, w.z)};
      bb.max = {std::max(bb.max.x, w.x), std::max(bb.max.y, w.y), std::max(bb.max.z, w.z)};
      ++n;
    });
  if (n == 0)
    throw InputError("", std::nullopt, "box",
                     "no region or known-region vertex and no box: nothing to reconstruct",
                     "add regions to the sections or give a box");
  r.spacing_mm = typical_section_spacing_mm(s);
  const double diag = norm(bb.max - bb.min);
  if (opt.margin_mm) {
    check_finite_margin(*opt.margin_mm);
    r.margin_mm = *opt.margin_mm;
  } else {
    r.margin_mm = std::max(r.spacing_mm, 0.05 * diag);
  }
  const double m = r.margin_mm;
  r.box = {{bb.min.x - m, bb.min.y - m, bb.min.z - m}, {bb.max.x + m, bb.max.y + m, bb.max.z + m}};
  if (!(r.box.min.x < r.box.max.x && r.box.min.y < r.box.max.y && r.box.min.z < r.box.max.z))
    throw InputError("", std::nullopt, opt.margin_mm ? "margin" : "box",
                     "the data span no volume and the margin is 0: the box would be empty",
                     "pass --margin MM > 0 or give a box");
  return r;
}

}  // namespace xsect::core
