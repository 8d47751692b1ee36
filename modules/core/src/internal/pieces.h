#pragma once
// PRIVATE to xsect::core. The contract between the 2D stage (extended images -> affine
// front pieces, src/pieces.cpp) and the 3D stage (minimization diagram, src/diagram.cpp).
// May include CGAL; never include from a public header.
#include <CGAL/Exact_predicates_exact_constructions_kernel.h>

#include <cstdint>
#include <vector>

#include "xsect/core/reconstruct.h"

namespace xsect::core::internal {

using K = CGAL::Epeck;
using FT = K::FT;

/// One affine piece of one front: a convex polyhedron Omega on which the arrival time
/// tau is affine and the carried label is constant (DESIGN §3 step 1 made label-uniform,
/// so step 3's prism split is already done in 2D).
///   Omega = box ∩ ∩_i { y : bounds[i].oriented_side(y) != CGAL::ON_POSITIVE_SIDE }
///   tau(y) = tau_grad · (y - ORIGIN) + tau_const
struct Piece {
  std::int32_t section = 0;  ///< input section index; box faces -1..-6
  std::int32_t label = 0;
  std::vector<K::Plane_3> bounds;
  K::Vector_3 tau_grad;
  FT tau_const;
  CGAL::Bbox_3 bbox;         ///< double bounding box of Omega (for cheap rejection)
};

/// Box faces first (-1..-6: x-min, x-max, y-min, y-max, z-min, z-max), then the sections in
/// input order: insertion order = tie-break order (earlier wins ties, DESIGN §2).
std::vector<Piece> build_pieces(const sections::SectionSet& s, const ResolvedBox& box,
                                const ReconstructOptions& opt);

}  // namespace xsect::core::internal
