#pragma once
// Test helper: an independent plain-double evaluator of DESIGN.md §2 (arrival times of the
// box faces and of every section, earliest front wins, label from the extended image) for
// sections whose known region is convex (one counter-clockwise ring) or absent, and a grid
// comparison of a reconstruction against it away from interfaces. Plain doubles are fine
// there: points closer than `min_gap` to a differently-labelled front are skipped.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <utility>
#include <vector>

#include "common/point_in_surface.h"
#include "xsect/core/reconstruct.h"
#include "xsect/meshing/label_stats.h"
#include "xsect/sections/section_set.h"

namespace xsect::test {

using sections::Label;
using sections::Section;
using sections::SectionSet;

inline bool in_ring(const Ring2& r, Point2 p) {
  bool in = false;
  for (std::size_t i = 0, j = r.size() - 1; i < r.size(); j = i++) {
    const Point2 a = r[i], b = r[j];
    if ((a.y > p.y) != (b.y > p.y) && p.x < (b.x - a.x) * (p.y - a.y) / (b.y - a.y) + a.x) in = !in;
  }
  return in;
}
inline bool in_poly(const Polygon2WithHoles& P, Point2 p) {
  if (!in_ring(P.outer, p)) return false;
  for (const auto& h : P.holes)
    if (in_ring(h, p)) return false;
  return true;
}
inline Label image_label(const Section& s, Point2 p) {
  for (const auto& r : s.regions)
    if (in_poly(r.shape, p)) return r.label;
  return 0;
}

/// tau and label of section s at y; convex known region (one ring, counter-clockwise).
inline std::pair<double, Label> arrival(const Section& s, const Point3& y, double w) {
  const Vector3 n = (1 / norm(s.normal())) * s.normal();
  const double h = std::abs(dot(y - s.origin, n));
  const Point2 p = s.to_plane(y);
  if (!s.known) return {h, image_label(s, p)};
  const Ring2& K = (*s.known)[0].outer;
  double a = 0;
  int best = -1;
  for (std::size_t j = 0; j < K.size(); ++j) {
    const Point2 A = K[j], B = K[(j + 1) % K.size()];
    const double dx = B.x - A.x, dy = B.y - A.y, l = std::hypot(dx, dy);
    const double d = -(dx * (p.y - A.y) - dy * (p.x - A.x)) / l;  // > 0 right of A->B (outside)
    if (d > a) a = d, best = int(j);
  }
  if (best < 0) return {h, image_label(s, p)};
  const Point2 A = K[std::size_t(best)], B = K[(std::size_t(best) + 1) % K.size()];
  const double dx = B.x - A.x, dy = B.y - A.y, l2 = dx * dx + dy * dy, l = std::sqrt(l2);
  double t = ((p.x - A.x) * dx + (p.y - A.y) * dy) / l2;
  t = std::min(1 - 1e-7 / l, std::max(1e-7 / l, t));
  const Point2 foot{A.x + t * dx - 1e-7 * dy / l, A.y + t * dy + 1e-7 * dx / l};
  return {std::max(a / w, h), image_label(s, foot)};
}

/// Label at y and the gap to the best differently-labelled arrival (box faces label 0).
inline std::pair<Label, double> reference_label(const SectionSet& s, const Box3& b, const Point3& y, double w) {
  std::vector<std::pair<double, Label>> arr = {{y.x - b.min.x, 0}, {b.max.x - y.x, 0}, {y.y - b.min.y, 0},
                                               {b.max.y - y.y, 0}, {y.z - b.min.z, 0}, {b.max.z - y.z, 0}};
  for (const auto& sec : s.sections) arr.push_back(arrival(sec, y, w));
  std::size_t best = 0;
  for (std::size_t i = 1; i < arr.size(); ++i)
    if (arr[i].first < arr[best].first) best = i;
  double gap = HUGE_VAL;
  for (const auto& a : arr)
    if (a.second != arr[best].second) gap = std::min(gap, a.first - arr[best].first);
  return {arr[best].second, gap};
}

/// Compares the mesh with the reference at n^3 grid points at least `min_gap` from any
/// differently-labelled front; returns the number of points compared.
inline int compare_on_grid(const core::Reconstruction& r, const SectionSet& s, double w, int n, double min_gap) {
  const Box3& b = r.box.box;
  std::vector<std::pair<Label, meshing::LabelSurface>> surf;
  for (Label l : meshing::labels_in(r.interfaces)) surf.emplace_back(l, meshing::extract_label_surface(r.interfaces, l));
  int compared = 0, wrong = 0;
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j)
      for (int k = 0; k < n; ++k) {
        const Point3 y{b.min.x + (i + 0.37) * (b.max.x - b.min.x) / n, b.min.y + (j + 0.41) * (b.max.y - b.min.y) / n,
                       b.min.z + (k + 0.43) * (b.max.z - b.min.z) / n};
        const auto [l, gap] = reference_label(s, b, y, w);
        if (gap < min_gap) continue;
        Label got = 0;
        int inside = 0;
        for (const auto& [lab, su] : surf)
          if (is_inside(su, y)) got = lab, ++inside;
        if (inside > 1) got = -1;
        if (got != l && wrong++ < 5) ADD_FAILURE() << "label " << got << " != reference " << l << " at " << y.x << " " << y.y << " " << y.z;
        ++compared;
      }
  return compared;
}

}  // namespace xsect::test
