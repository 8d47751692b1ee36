#pragma once
// PRIVATE to xsect::core. Merging adjacent convex cells of one owner and label whose union
// is convex (fewer cells in the diagram and the label cells: less time and memory in every
// later stage; the partition does not change).
#include <cstddef>
#include <vector>

#include "internal/diagram_build.h"

namespace xsect::core::internal {

/// Exact test: is A ∪ B convex, for convex A with face `fa` and B with face `fb` on the same
/// plane with opposite orientations (A and B on opposite sides of it)?
/// True iff the two faces are the same polygon (same vertex set; identical vertex handles or
/// exactly equal points) and every vertex of B off that plane is on the closed inner side of
/// every other face plane of A, and vice versa; then A ∪ B is the intersection of all those
/// halfspaces. Faces whose loops differ only by collinear vertices are rejected
/// (conservative: never a wrong merge).
/// Cost: O(F_A·V_B + F_B·V_A) filtered side tests (a face on the same plane decides by
/// plane ids); no vertex matching (the side tests imply one polygon).
bool union_is_convex(const ConvexPolyhedron& a, int fa, const ConvexPolyhedron& b, int fb,
                     const PlaneTable& t);

/// A ∪ B for a pair accepted by union_is_convex, built from A's and B's own vertices (the
/// handles are shared with the neighbours, nothing is constructed): B's vertices on the
/// common face are matched to A's by their neighbour planes, or where those differ (a crease
/// along the common face) by exact equality (vertex side tests on the defining planes);
/// coplanar faces joined, the points left inside an edge dropped. Only if that fails
/// (collinear vertices, no defining planes) `box` (a polyhedron containing both, e.g. the
/// diagram's box) is clipped by the face planes of A and B other than the common one.
/// Either way every ConvexPolyhedron invariant holds (vertices from three table planes).
/// Cost: O(V + E·k) for the direct join (k: the common face's vertex count); else one clip
/// per distinct plane.
ConvexPolyhedron merge_union(const ConvexPolyhedron& a, int fa, const ConvexPolyhedron& b, int fb,
                             const ConvexPolyhedron& box, const PlaneTable& t);

struct MergeStats {
  std::size_t passes = 0, candidates = 0, merges = 0;
};

/// Repeatedly merges pairs of cells with equal owner and label whose union is convex
/// (union_is_convex), until a pass merges nothing (or fewer than `min_merges` pairs: cells
/// merged in that pass stay unchecked, so a later call continues) or `max_passes` passes
/// ran. Candidate
/// pairs come from a face index (same plane id, owner and label, opposite orientations, same
/// face vertex count, overlapping face bounding boxes; a sweep per plane, never all pairs of
/// cells); the exact test decides. In each pass a cell merges at most once; pairs are taken
/// in a fixed order, so the result depends on the cells and their order only (not on
/// interval approximations, nor on `threads`). The order of the other cells is kept; a
/// merged cell takes the place of the first of its two cells.
/// The second cell of a merged pair becomes a *dead* cell (no faces, empty box, checked)
/// in its slot; the dead cells are removed (remove_dead_cells) before returning, or, when
/// `dead` is given, counted in *dead and removed only once they reach a third of `cells`
/// (then *dead is reset): a caller that merges often (build_diagram) moves the cells once
/// per growth of the holes instead of once per call. Every other stage and every function
/// taking cells expects no dead cells (build_diagram removes them before returning).
/// Cost per pass: O(C·F log) for the index (its per-cell keys, face entries and sweeps
/// parallel on `threads`), the exact tests on candidates (parallel), one merge_union per
/// merge (parallel).
MergeStats merge_cells(std::vector<DiagramCell>& cells, const ConvexPolyhedron& box,
                       const PlaneTable& t, int threads, int max_passes = 16,
                       std::size_t min_merges = 1, std::size_t* dead = nullptr);

/// Removes the dead cells (no faces: see merge_cells), keeping the order of the others.
void remove_dead_cells(std::vector<DiagramCell>& cells);

}  // namespace xsect::core::internal
