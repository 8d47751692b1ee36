#pragma once
// PRIVATE to xsect::core: building blocks of the extended image outside K (pieces_exterior.cpp,
// pieces_skeleton.cpp). Exact (Epeck) throughout.
#include <vector>

#include "internal/pieces_2d.h"

namespace xsect::core::internal {

/// A maximal straight piece of a known-region boundary ring (p -> q, K on the left) with
/// the labels just inside it: strip k starts at strips[k].from (strips[0].from == p) and
/// ends where strip k+1 starts (the last one at q). Consecutive strips differ in label.
struct StraightEdge {
  Point2E p, q;
  struct Strip {
    Point2E from;
    sections::Label label;
  };
  std::vector<Strip> strips;
};

/// Merges the runs of one closed ring into maximal straight edges (exactly collinear
/// consecutive runs join; their label changes become strip boundaries). O(runs).
std::vector<StraightEdge> straight_edges(const std::vector<BoundaryRun>& runs);

/// a_e(x): the offset distance from the line of e, positive on the right (outside K):
/// lambda * cross(x - p, q - p) with lambda = 1/|q - p| rounded once in double, then exact.
/// Vanishes exactly on the edge line. On exact values (Affine2 leaves: ExactAffine2::lazy).
ExactAffine2 offset_of_edge(const StraightEdge& e);

/// Cuts a convex face of edge e into the label strips of e (lines through the strip starts,
/// perpendicular to e), each carrying offset `a`. Empty strips are dropped.
std::vector<LabelledConvex2> cut_into_strips(const Ring2E& face, const StraightEdge& e,
                                             const Affine2& a);

/// Convex K (edges counter-clockwise, all corners strict left turns): face of e = domain ∩
/// { a_e >= 0 } ∩ { a_e >= a_j, all j }, i.e. the argmax of a = max_j a_j. O(m^2) clips,
/// most of which are rejected by a sign test of the polygon's vertices.
std::vector<LabelledConvex2> extend_image_convex(const std::vector<StraightEdge>& edges,
                                                 const Ring2E& domain,
                                                 std::vector<LabelledConvex2>* faces = nullptr);

/// General K (nonconvex, holes, several polygons): exterior straight skeleton faces made
/// exact (pieces_skeleton.cpp, docs/core-fronts.md).
std::vector<LabelledConvex2> extend_image_skeleton(const sections::Section& sec,
                                                   const std::vector<KnownPolygonRuns>& boundaries,
                                                   const Ring2E& domain,
                                                   std::vector<LabelledConvex2>* faces = nullptr);

}  // namespace xsect::core::internal
