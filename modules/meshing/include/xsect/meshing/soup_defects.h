#pragma once
/// xsect::meshing — exact geometric defects of a triangle soup on its double coordinates:
/// zero-area triangles and pairs of triangles that meet other than in a shared vertex or a
/// shared edge. Shared by the validator (xsect::eval) and the rounding repair of the core,
/// so both judge a mesh by the same predicates. CGAL (Epeck) stays inside the .cpp.
#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <utility>
#include <vector>

#include "xsect/meshing/interface_mesh.h"

namespace xsect::meshing {

struct SoupDefects {
  /// Per triangle: two equal corners (after identifying vertices with equal coordinates) or
  /// three collinear corners (exact).
  std::vector<char> degenerate;
  /// Pairs (i < j, sorted) of non-degenerate triangles meeting improperly: anything beyond
  /// their common vertices / common edge, coplanar overlap across a shared edge, or the same
  /// triangle twice. Exact predicates on the doubles.
  std::vector<std::pair<std::size_t, std::size_t>> intersecting;
};

/// Vertices with equal coordinates count as one (a soup need not be welded). Candidate pairs
/// come from CGAL::box_self_intersection_d on the triangles' bounding boxes, each decided by
/// exact predicates. O(T log T + K) for K candidate pairs.
/// With `parallel` (a loop runner such as pool_loop of parallel.h: it must call body(i) once
/// for every i in [0, n), on any threads), the boxes are cut into slabs along x (by rank of
/// xmin, at most 64 of about 1,000 boxes or more each) and each slab's box search and exact
/// tests run as one body; the result is the same.
/// \pre every index of `t` is a valid index of `v`.
using ParallelLoop = std::function<void(std::size_t n, const std::function<void(std::size_t)>& body)>;
SoupDefects find_soup_defects(const std::vector<Point3>& v, const std::vector<Tri>& t,
                              const ParallelLoop& parallel = {});

/// Identifies vertices with equal coordinates (== on doubles: -0.0 equals 0.0): ids[i] is
/// the number of distinct coordinate triples whose first occurrence comes before that of
/// v[i]'s, so ids are given in order of first occurrence; `first` (optional) receives the
/// index of each id's first vertex. O(n log n), one sort (a std::map per point was ~0.1 s at
/// 130,000 points).
std::vector<std::size_t> equal_coordinate_ids(const std::vector<Point3>& v, std::vector<std::size_t>* first = nullptr);

/// Which vertices count as one in find_soup_defects_of.
enum class VertexIdentity {
  equal_coordinates,  ///< as find_soup_defects: a soup need not be welded
  index,              ///< as the fairing guard: two vertices are one only by index
};

/// The defects involving the triangles in `candidates` only: (t, t) for a degenerate
/// candidate t, (t, u) for a candidate t meeting any non-degenerate triangle u improperly
/// (same predicate as find_soup_defects; a pair of two candidates is reported once; the
/// list is sorted). Used by the fairing guard after moving a few vertices. Exact predicates
/// on the doubles (Epick: no construction is made). The pairs of meeting boxes come from a
/// uniform grid (cell size: the median of the triangles' largest box extents; each pair
/// taken in the one cell holding the lowest corner of the boxes' intersection), O(T + the
/// entries sharing a cell + K) for K candidate pairs (box_intersection_d's sorts before:
/// the 22 full guard rounds of the frog's fairing, every 8th slice, 13.4–15.6 s with it,
/// 9.6–9.8 s with the grid, exact tests included; docs/fairing.md). With fewer candidates than a quarter of
/// the triangles, only the triangles whose boxes reach a cell (of a 32^3 grid over the
/// vertices) that a candidate's box covers are entered (the pairs are the same).
/// `filter_direction` e (optional, any nonzero double vector): a box pair whose triangles'
/// extents along e (p·e bounded outward for rounding) are disjoint is rejected before the
/// exact test. Triangles thin along e and stacked along it (a dense sweep of nearly parallel
/// frames: needles whose coordinate boxes all overlap) then cost no exact test. Only
/// disjoint pairs are dropped, so the result is the same with or without it.
/// `threads` > 1: the grid's pair loops with their exact tests run on up to that many
/// threads of the pool (parallel.h; the buckets cut into chunks, each chunk's pairs apart,
/// merged in chunk order and sorted: the same list on any count).
std::vector<std::pair<std::int32_t, std::int32_t>> find_soup_defects_of(
    const std::vector<Point3>& v, const std::vector<Tri>& t, const std::vector<std::int32_t>& candidates,
    VertexIdentity identity, const std::optional<Vector3>& filter_direction = std::nullopt, int threads = 1);

/// find_soup_defects_of (vertex identity by index) for a sequence of calls on one
/// triangulation whose vertices move a few at a time between calls (the fairing guard's
/// rounds: after the first round of a step only the halved vertices move). Keeps the grid of
/// the triangles' boxes (as find_soup_defects_of's), the exact points and each triangle's
/// degeneracy between calls and updates them for the candidates only, so a call with C
/// candidates costs O(C · the triangles near them) instead of O(T). A call with at least a
/// quarter of the triangles as candidates (or after that many were updated) rebuilds it
/// (O(T), as find_soup_defects_of). Same result as find_soup_defects_of(v, t, candidates,
/// VertexIdentity::index, filter_direction), call by call (unit test
/// `SoupDefectIndex.FindsTheSamePairsAsTheWholeSearchOverRandomMoves`).
/// `threads` > 1: a rebuild's per-triangle work (exact degeneracy, box, extent, cells), its
/// pair loops with their exact tests (the buckets cut into chunks) and an update's
/// candidates' searches run on up to that many threads of the pool (parallel.h); the pairs
/// of each chunk are collected apart and merged in chunk order before the sort, so the
/// result does not depend on it (unit test `SoupDefectIndex.SameResultOnAnyThreadCount`).
/// \pre at every call, every triangle with a vertex whose coordinates differ from those at
/// the previous call is a candidate (the first call may have any positions).
class SoupDefectIndex {
 public:
  SoupDefectIndex(std::vector<Tri> t, const std::optional<Vector3>& filter_direction, int threads = 1);
  ~SoupDefectIndex();
  SoupDefectIndex(SoupDefectIndex&&) noexcept;
  SoupDefectIndex& operator=(SoupDefectIndex&&) noexcept;
  std::vector<std::pair<std::int32_t, std::int32_t>> defects_of(const std::vector<Point3>& v,
                                                                const std::vector<std::int32_t>& candidates);
  /// Calls so far that rebuilt the index (for the guard's statistics and the tests).
  std::size_t rebuilds() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace xsect::meshing
