// Section constraints of the fairing (fair.h): exact on-known-region and side-of-plane
// tests on double input. The only Epeck TU of the module.
#include <CGAL/Exact_predicates_exact_constructions_kernel.h>
#include <CGAL/Interval_nt.h>
#include <CGAL/Polygon_2_algorithms.h>
#include <CGAL/intersections.h>

#include <Eigen/Eigenvalues>

#include <cmath>
#include <limits>

#include "internal.h"

namespace xsect::fairing::detail {
namespace {

using K = CGAL::Epeck;
using FT = K::FT;
using I = CGAL::Interval_nt<false>;

/// The rounding slack of one double coordinate: one full ulp above |x| (at least twice the
/// round-to-nearest error of any real that rounds to x).
double ulp(double x) {
  const double a = std::abs(x);
  return std::nextafter(a, std::numeric_limits<double>::infinity()) - a;
}

struct ExactSection {
  K::Point_3 o;
  K::Vector_3 u, v, n;
  bool whole_plane = true;
  std::vector<std::vector<K::Point_2>> rings;  // outer rings and holes, in order
  std::vector<int> ring_owner;                 // polygon index of each ring
  std::vector<char> ring_is_hole;
  std::size_t polygons = 0;
};

ExactSection exact_section(const sections::Section& s) {
  ExactSection e;
  e.o = K::Point_3(s.origin.x, s.origin.y, s.origin.z);
  e.u = K::Vector_3(s.u.x, s.u.y, s.u.z);
  e.v = K::Vector_3(s.v.x, s.v.y, s.v.z);
  e.n = CGAL::cross_product(e.u, e.v);
  if (s.known) {
    e.whole_plane = false;
    for (const auto& poly : *s.known) {
      auto add = [&](const Ring2& r, bool hole) {
        std::vector<K::Point_2> ring;
        for (const auto& q : r) ring.emplace_back(q.x, q.y);
        e.rings.push_back(std::move(ring));
        e.ring_owner.push_back(static_cast<int>(e.polygons));
        e.ring_is_hole.push_back(hole);
      };
      add(poly.outer, false);
      for (const auto& h : poly.holes) add(h, true);
      ++e.polygons;
    }
  }
  return e;
}

/// Closed containment of the in-plane point q in the known region (even-odd over the
/// rings of each polygon: inside the outer ring and not strictly inside a hole).
bool in_known(const ExactSection& e, const K::Point_2& q) {
  std::vector<char> inside(e.polygons, 0), in_hole(e.polygons, 0);
  for (std::size_t r = 0; r < e.rings.size(); ++r) {
    const auto side = CGAL::bounded_side_2(e.rings[r].begin(), e.rings[r].end(), q, K());
    if (e.ring_is_hole[r]) {
      if (side == CGAL::ON_BOUNDED_SIDE) in_hole[e.ring_owner[r]] = 1;
    } else if (side != CGAL::ON_UNBOUNDED_SIDE) {
      inside[e.ring_owner[r]] = 1;
    }
  }
  for (std::size_t k = 0; k < e.polygons; ++k)
    if (inside[k] && !in_hole[k]) return true;
  return false;
}

/// Does the rectangle [q ± (ru, rv)] meet the closed known region?
bool rectangle_meets_known(const ExactSection& e, const K::Point_2& q, const FT& ru,
                           const FT& rv) {
  if (e.whole_plane || in_known(e, q)) return true;
  const K::Iso_rectangle_2 box(K::Point_2(q.x() - ru, q.y() - rv),
                               K::Point_2(q.x() + ru, q.y() + rv));
  for (const auto& ring : e.rings)
    for (std::size_t i = 0, n = ring.size(); i < n; ++i)
      if (CGAL::do_intersect(K::Segment_2(ring[i], ring[(i + 1) % n]), box)) return true;
  return false;
}

}  // namespace

std::vector<char> on_known_regions(const std::vector<Point3>& pts, const sections::SectionSet& s,
                                   double slack_mm) {
  std::vector<char> on(pts.size(), 0);
  std::vector<ExactSection> ex;
  ex.reserve(s.sections.size());
  for (const auto& sec : s.sections) ex.push_back(exact_section(sec));
  for (std::size_t i = 0; i < pts.size(); ++i) {
    const Point3& p = pts[i];
    // Half-widths rounded up, so the box holds every point within ulp + slack.
    auto up = [&](double x) {
      return std::nextafter(ulp(x) + slack_mm, std::numeric_limits<double>::infinity());
    };
    const double h[3] = {up(p.x), up(p.y), up(p.z)};
    for (std::size_t k = 0; k < s.sections.size() && !on[i]; ++k) {
      const sections::Section& sec = s.sections[k];
      // Cheap reject: the plane is certainly farther than the slack (interval bound).
      {
        CGAL::Protect_FPU_rounding<true> guard;
        const I ux(sec.u.x), uy(sec.u.y), uz(sec.u.z), vx(sec.v.x), vy(sec.v.y), vz(sec.v.z);
        const I nx = uy * vz - uz * vy, ny = uz * vx - ux * vz, nz = ux * vy - uy * vx;
        const I d = (I(p.x) - I(sec.origin.x)) * nx + (I(p.y) - I(sec.origin.y)) * ny +
                    (I(p.z) - I(sec.origin.z)) * nz;
        const I r = CGAL::abs(nx) * I(h[0]) + CGAL::abs(ny) * I(h[1]) + CGAL::abs(nz) * I(h[2]);
        if (CGAL::abs(d).inf() > r.sup()) continue;
      }
      const ExactSection& e = ex[k];
      const K::Point_3 P(p.x, p.y, p.z);
      const K::Vector_3 d = P - e.o;
      const FT hx(h[0]), hy(h[1]), hz(h[2]);
      auto slack = [&](const K::Vector_3& w) {
        return CGAL::abs(w.x()) * hx + CGAL::abs(w.y()) * hy + CGAL::abs(w.z()) * hz;
      };
      if (CGAL::abs(d * e.n) > slack(e.n)) continue;
      const K::Point_2 q(d * e.u, d * e.v);
      if (rectangle_meets_known(e, q, slack(e.u), slack(e.v))) on[i] = 1;
    }
  }
  return on;
}

namespace {

/// The exact side of p for section `sec`, where the interval filter could not decide.
int exact_side(const Point3& p, const sections::Section& sec) {
  const K::Vector_3 u(sec.u.x, sec.u.y, sec.u.z), v(sec.v.x, sec.v.y, sec.v.z);
  const K::Vector_3 d = K::Point_3(p.x, p.y, p.z) - K::Point_3(sec.origin.x, sec.origin.y, sec.origin.z);
  return static_cast<int>(CGAL::sign(d * CGAL::cross_product(u, v)));
}

}  // namespace

SectionSides::SectionSides(const sections::SectionSet& s) : s_(&s) {
  CGAL::Protect_FPU_rounding<true> guard;
  for (const auto& sec : s.sections) {
    const I ux(sec.u.x), uy(sec.u.y), uz(sec.u.z), vx(sec.v.x), vy(sec.v.y), vz(sec.v.z);
    const I nx = uy * vz - uz * vy, ny = uz * vx - ux * vz, nz = ux * vy - uy * vx;
    normal_.push_back({nx.inf(), nx.sup(), ny.inf(), ny.sup(), nz.inf(), nz.sup()});
  }
}

void SectionSides::operator()(const Point3& p, std::vector<std::int8_t>& out) const {
  const std::size_t b = out.size(), S = normal_.size();
  out.resize(b + S);
  bool any_uncertain = false;
  {
    CGAL::Protect_FPU_rounding<true> guard;
    for (std::size_t k = 0; k < S; ++k) {
      const sections::Section& sec = s_->sections[k];
      const std::array<double, 6>& n = normal_[k];
      const I nx(n[0], n[1]), ny(n[2], n[3]), nz(n[4], n[5]);
      // interval sign of (p - o)·(u × v); undecided: 2, then exact below
      const I d = (I(p.x) - I(sec.origin.x)) * nx + (I(p.y) - I(sec.origin.y)) * ny +
                  (I(p.z) - I(sec.origin.z)) * nz;
      const bool certain = d.inf() > 0 || d.sup() < 0 || (d.inf() == 0 && d.sup() == 0);
      out[b + k] = static_cast<std::int8_t>(!certain ? 2 : d.inf() > 0 ? 1 : d.sup() < 0 ? -1 : 0);
      any_uncertain = any_uncertain || !certain;
    }
  }
  if (any_uncertain)  // exact, with the rounding mode restored
    for (std::size_t k = 0; k < S; ++k)
      if (out[b + k] == 2) out[b + k] = static_cast<std::int8_t>(exact_side(p, s_->sections[k]));
}

std::optional<Vector3> principal_section_normal(const sections::SectionSet& s) {
  Eigen::Matrix3d m = Eigen::Matrix3d::Zero();
  for (const auto& sec : s.sections) {
    const Vector3 n = sec.normal();
    const double l = norm(n);
    if (!(l > 0)) continue;
    const Eigen::Vector3d e(n.x / l, n.y / l, n.z / l);
    m += e * e.transpose();
  }
  if (m.isZero()) return std::nullopt;
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> solver(m);  // eigenvalues ascending
  const Eigen::Vector3d e = solver.eigenvectors().col(2);
  if (!e.allFinite()) return std::nullopt;
  return Vector3{e.x(), e.y(), e.z()};
}

}  // namespace xsect::fairing::detail
