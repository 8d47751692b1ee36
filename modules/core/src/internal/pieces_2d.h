#pragma once
// PRIVATE to xsect::core: the 2D (in-plane) half of the 2D stage (DESIGN §2, §3 step 1).
// All coordinates are a section's exact in-plane coordinates (s, t); see pieces.cpp for how
// they relate to world space. Everything here is exact (Epeck); no tolerance anywhere.
#include <optional>
#include <type_traits>
#include <vector>

#include "internal/pieces.h"
#include "xsect/sections/section_set.h"

namespace xsect::core::internal {

using Point2E = K::Point_2;
using Ring2E = std::vector<Point2E>;

/// The exact (non-lazy, GMP rational) kernel under K. Constructions of the 2D stage are
/// computed on its values and handed on as lazy *leaves* (leaf(), below), not as lazy
/// expressions: with CGAL_HAS_THREADS every lazy object's first exact evaluation runs under
/// std::call_once, and glibc's call_once ends with a futex wake-up system call, so an
/// expression DAG costs one system call per node when it is evaluated (fan phantom: ~40,000
/// per pieces stage, ~20% of its time, before). The exact values are the same either way.
using EK = K::Exact_kernel;
/// A lazy leaf holding an exact value (its interval is the tightest one around it, as that
/// of an evaluated expression is).
inline FT leaf(const EK::FT& x) { return FT(x); }
inline Point2E leaf(const EK::Point_2& p) { return Point2E(Point2E::Rep(p)); }

/// A point (x, y) as integers (X, Y, W), W > 0, x = X/W, y = Y/W: exact constructions as
/// a few integer products instead of rational operations that each reduce by gcds.
struct Hom2 {
  mpz_class x, y, w;
};
inline Hom2 homogeneous(const EK::Point_2& e) {
  static_assert(std::is_same_v<EK::FT, mpq_class>, "the exact kernel's FT is expected to be mpq_class");
  const mpq_class &x = e.x(), &y = e.y();
  if (x.get_den() == y.get_den()) return {x.get_num(), y.get_num(), x.get_den()};
  return {x.get_num() * y.get_den(), y.get_num() * x.get_den(), x.get_den() * y.get_den()};
}

/// f(p) = a*s + b*t + c: an exact affine function of the plane.
struct Affine2 {
  FT a = 0, b = 0, c = 0;
  FT operator()(const Point2E& p) const { return a * p.x() + b * p.y() + c; }
};
/// Affine2 on exact values (for computing; Affine2 leaves are made from it).
struct ExactAffine2 {
  EK::FT a, b, c;
  EK::FT operator()(const EK::Point_2& p) const { return a * p.x() + b * p.y() + c; }
  Affine2 lazy() const { return {leaf(a), leaf(b), leaf(c)}; }
};
inline ExactAffine2 exact_of(const Affine2& f) { return {CGAL::exact(f.a), CGAL::exact(f.b), CGAL::exact(f.c)}; }

/// One convex labelled polygon of a section's extended image E_Q.
/// `ring`: counter-clockwise, >= 3 vertices, no two consecutive edges collinear, nonzero area.
/// `offset`: nullopt inside the known region (a = 0 there); otherwise the exterior mitered
/// offset distance a(p) on this polygon, affine (DESIGN §3), >= 0 on the polygon.
struct LabelledConvex2 {
  Ring2E ring;
  sections::Label label = 0;
  std::optional<Affine2> offset;
};

/// A piece of a known-region boundary ring: the image label just inside, K on the left of
/// from -> to. The runs of one ring are consecutive and close up.
struct BoundaryRun {
  Point2E from, to;
  sections::Label label = 0;
};
struct KnownPolygonRuns {
  std::vector<BoundaryRun> outer;               ///< counter-clockwise
  std::vector<std::vector<BoundaryRun>> holes;  ///< clockwise
};

/// Result of labelling the image inside the known region.
struct KnownImage2 {
  std::vector<LabelledConvex2> inside;       ///< convex parts of K ∩ D, one label each
  /// Convex parts of K ∩ D from a triangulation of D and K's rings alone (labels and region
  /// vertices inside K ignored; one part for convex K); D itself for a full section.
  std::vector<Ring2E> known_parts;
  std::vector<KnownPolygonRuns> boundaries;  ///< empty for a full section
};

/// Labels the image of `sec` on its known region K (D itself when sec.known is nullopt),
/// clipped to the convex domain `domain` (the box cross-section, counter-clockwise), and
/// decomposes K ∩ D into convex labelled polygons (constrained Delaunay triangulation of all
/// rings with exact intersections, then Hertel–Mehlhorn merging of same-label triangles).
/// Also returns, for a partial section, the labels along the full boundary of K (not clipped).
/// Cost: O(N log N) for the triangulation of N ring vertices (+ intersections), plus
/// O(C·N) exact point-in-polygon tests for C connected components of the subdivision.
/// Throws InputError if two regions overlap.
KnownImage2 label_known_region(const sections::Section& sec, const Ring2E& domain);

/// Clips a convex counter-clockwise polygon by { f <= 0 } (Sutherland–Hodgman, exact).
/// Returns an empty ring when the remainder has zero area. Collinear vertices are dropped.
/// New vertices are lazy leaves computed on exact values.
Ring2E clip_convex(const Ring2E& poly, const ExactAffine2& f);

/// Drops repeated and straight (collinear) vertices of a convex ring; empty if degenerate.
Ring2E normalize_convex(const Ring2E& poly);

/// The extended image outside K, clipped to `domain`: convex labelled polygons carrying the
/// affine offset distance a. Covers D \ K exactly (with the interior parts: all of D).
/// Convex K (one polygon, no holes, convex): a = max_j a_j over edge lines, each face is
/// { a_e >= a_j for all j }, cut into strips perpendicular to e through its label changes.
/// Otherwise: exterior straight skeleton of K, recomputed exactly (docs/core-fronts.md).
/// `faces` (optional) receives the convex parts before the cut into label strips (offset set,
/// label meaningless): the affine-tau pieces outside K. `convex_max` (optional) is set to
/// whether K took the convex path, i.e. a = max(0, max over the faces' offsets) on all of D.
std::vector<LabelledConvex2> extend_image(const sections::Section& sec,
                                          const std::vector<KnownPolygonRuns>& boundaries,
                                          const Ring2E& domain,
                                          std::vector<LabelledConvex2>* faces = nullptr,
                                          bool* convex_max = nullptr);

}  // namespace xsect::core::internal
