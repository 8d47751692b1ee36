#pragma once
// PRIVATE to xsect::core. The contract between the 2D stage (extended images -> affine
// front pieces, src/pieces.cpp) and the 3D stage (minimization diagram, src/diagram.cpp;
// label cells, src/label_cells.cpp). May include CGAL; never include from a public header.
#include <CGAL/Exact_predicates_exact_constructions_kernel.h>

#include <cstdint>
#include <vector>

#include "xsect/core/reconstruct.h"

namespace xsect::core::internal {

using K = CGAL::Epeck;
using FT = K::FT;

/// One affine piece of one front: a convex polyhedron Omega on which the arrival time tau is
/// affine (DESIGN §3). Pieces do NOT carry the section's labels: the diagram depends on tau
/// only. A full section gives 2 pieces ({h >= 0}, tau = h and {h <= 0}, tau = -h over the box
/// cross-section D), a partial one 2 per convex part of K ∩ D and 3 per convex part of an
/// exterior-skeleton face. The labels come from the section's ExtendedImage (step 3).
///   Omega = box ∩ ∩_i { y : bounds[i].oriented_side(y) != CGAL::ON_POSITIVE_SIDE }
///   tau(y) = tau_grad · (y - ORIGIN) + tau_const
struct Piece {
  std::int32_t section = 0;  ///< input section index; box faces -1..-6
  /// Label carried where the section has no ExtendedImage: box faces (0) and hand-made
  /// white-box pieces. Ignored for sections with an image.
  std::int32_t label = 0;
  std::vector<K::Plane_3> bounds;
  K::Vector_3 tau_grad;
  FT tau_const;
  CGAL::Bbox_3 bbox;         ///< double bounding box of Omega (for cheap rejection)
};

/// One convex labelled polygon of E_Q, in the section's (s, t), with its edge halfplanes
/// lifted to 3D prism planes (inside = closed negative side).
struct ImagePolygon {
  std::vector<K::Point_2> ring;  ///< counter-clockwise, convex, nonzero area
  std::int32_t label = 0;
  std::vector<K::Plane_3> prism;  ///< one per edge of `ring`
  double lo[2] = {0, 0}, hi[2] = {0, 0};  ///< rigorous double bbox of the ring in (s, t)
};

/// The extended image E_Q of one section (DESIGN §2): the image on K, label strips outside,
/// as exact convex labelled polygons that cover the box cross-section D exactly, with a
/// uniform-grid index over their (s, t) bounding boxes.
struct ExtendedImage {
  std::int32_t section = -1;     ///< -1: no image (section misses the box)
  K::Vector_3 s_grad, t_grad;    ///< s(y) = s_grad·y + s_const, likewise t (exact)
  FT s_const, t_const;
  K::Plane_3 plane;              ///< the section plane h = 0 (exact, as the pieces use it)
  std::vector<ImagePolygon> polygons;
  /// Every vertex of the section's regions (outer rings and holes), exact, on `plane`. The
  /// convex polygons drop vertices inside straight runs; conform_mesh puts these back into
  /// the mesh so each input contour vertex is a mesh vertex (docs/core.md, step 4).
  std::vector<K::Point_3> contour_vertices;
  /// The rings of `contour_vertices`: ring i is [ends[i-1], ends[i]) (from 0), closed (its
  /// last vertex joins its first): the input contour edges.
  std::vector<std::size_t> contour_ring_ends;
  // grid index
  double glo[2] = {0, 0}, gcell[2] = {1, 1};
  int gn[2] = {0, 0};
  std::vector<std::vector<int>> bins;

  bool empty() const { return polygons.empty(); }
  /// Builds the grid index (called by build_pieces). O(polygons · bins touched).
  void build_index();
  /// Indices of the polygons whose bbox may meet [lo, hi] in (s, t); sorted, unique.
  std::vector<int> candidates(const double lo[2], const double hi[2]) const;
  /// Label of a polygon containing the foot of y (closed test; first by index). For tests
  /// and checks. -1 if none (foot outside D).
  std::int32_t label_at(const K::Point_3& y) const;
};

struct FrontPieces {
  /// Box faces first (-1..-6: x-min, x-max, y-min, y-max, z-min, z-max), then the sections
  /// in input order: index order = tie-break order (earlier wins ties, DESIGN §2; the
  /// diagram inserts in another order, internal/insertion_order.h, but keeps this rule).
  std::vector<Piece> pieces;
  std::vector<ExtendedImage> images;  ///< one per input section (empty if it misses the box)
};

/// Cost: per section one CDT of its rings plus its exterior skeleton (docs/core-fronts.md).
FrontPieces build_pieces(const sections::SectionSet& s, const ResolvedBox& box,
                         const ReconstructOptions& opt);

}  // namespace xsect::core::internal
