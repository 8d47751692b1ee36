#pragma once
/// Private to the sphere phantom: the exact overlay of labelled simple polygons in one
/// section plane (CGAL lives only in sphere_phantom_overlay.cpp).
#include <optional>
#include <string>
#include <vector>

#include "xsect/common/geometry.h"
#include "xsect/sections/section_set.h"

namespace xsect::eval::detail {

/// One input polygon: a simple ring (either orientation, consecutive vertices distinct)
/// and the label bit(s) it stands for.
struct PhantomRing {
  Ring2 ring;
  unsigned bits = 0;
};

struct PhantomOverlay {
  /// Faces of the overlay with a non-zero label (OR of the bits of the rings containing
  /// them; inside `known` when given), outer ring CCW, holes CW, vertices rounded to double
  /// once per overlay vertex (shared by every face using it).
  std::vector<sections::Region> regions;
  /// With a known ring: its boundary as traced through the overlay (CCW, same rounded
  /// vertices as the regions).
  std::optional<Ring2> known;
  /// false if rounding would change the overlay's combinatorics (a new crossing, a merged
  /// vertex, a changed cyclic order) or a face boundary would touch itself; `problem` says
  /// what. The regions are then not usable.
  bool ok = true;
  std::string problem;
};

/// Exact overlay (CGAL Arrangement_2, Epeck) of `rings`, optionally restricted to `known`.
/// Labels: every ring contributes its `bits`; `known` must not share bits with rings.
/// Cost: O((n + k) log n) exact operations for n input edges and k crossings.
PhantomOverlay phantom_overlay(const std::vector<PhantomRing>& rings,
                               const std::optional<Ring2>& known);

}  // namespace xsect::eval::detail
