#pragma once
// PRIVATE to xsect::core. The order in which build_diagram inserts the sections' pieces
// (docs/core-performance.md, "Insertion order"). Any order gives the same diagram as a
// point set (build_diagram breaks exact ties by piece index, not by insertion order); the
// order only changes how much work the incremental construction does.
#include <cstddef>
#include <map>
#include <vector>

#include "internal/pieces.h"

namespace xsect::core::internal {

/// The sections of `pieces` (indices >= 0, each once) in the order build_diagram inserts
/// them: a median-first bisection of the sections along their spread, so that each
/// section, when inserted, only recuts the region between already inserted neighbours
/// instead of the half of the box that an end section of a sweep takes first.
///
/// The spread is measured by a heuristic distance between sections (plain doubles: the
/// order is not part of the result): d(A, B) = (mean over A's sample points of their
/// distance to B's plane + the same for B on A's plane) / 2, with up to 64 contour vertices
/// of each section as its sample points (the centres of its pieces' boxes if it has none).
/// A group of sections is sorted along its two farthest-apart members (found by two
/// farthest-point sweeps) by d(·, a) − d(·, b); its median is inserted, and the halves are
/// split the same way, breadth first. On a sweep (a fan of frames, a parallel stack) that
/// is the bisection of the sweep; on crossing planes it is close to any other order.
/// Without an image for every section (hand-made pieces in tests) the input order is kept.
/// Cost: O(S log S) distances of O(64) each for S sections.
/// The pieces of every section (index >= 0), in ascending piece index, by ascending section
/// index; box faces (negative index) are left out. Computed once by build_diagram for both
/// the order and its insertion loop. O(P log S).
using PiecesBySection = std::map<int, std::vector<std::size_t>>;
PiecesBySection pieces_by_section(const std::vector<Piece>& pieces);

std::vector<int> section_insertion_order(const std::vector<Piece>& pieces, const PiecesBySection& by_section,
                                         const std::vector<ExtendedImage>& images);
inline std::vector<int> section_insertion_order(const std::vector<Piece>& pieces,
                                                const std::vector<ExtendedImage>& images) {
  return section_insertion_order(pieces, pieces_by_section(pieces), images);
}

}  // namespace xsect::core::internal
