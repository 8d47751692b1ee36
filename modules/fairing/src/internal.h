#pragma once
// Private to xsect::fairing: the CGAL-backed piece behind plain types.
//  - constraints.cpp (Epeck + interval filter): which vertices lie on a section's known
//    region, and on which side of every section plane a point lies.
//  - volume.cpp (Eigen): the per-label volume correction of the smoothing steps.
// The validity guard (degenerate / improperly intersecting triangles among those that moved)
// is meshing::find_soup_defects_of, the validator's predicate.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <functional>
#include <limits>
#include <optional>
#include <utility>
#include <vector>

#include "xsect/fairing/fair.h"
#include "xsect/meshing/interface_mesh.h"
#include "xsect/meshing/triangle_components.h"
#include "xsect/meshing/volume_sign.h"
#include "xsect/meshing/voxel_grid.h"
#include "xsect/sections/section_set.h"

namespace xsect::fairing::detail {

/// Label l's closed surface as the validator takes it: the triangles with l on one side, in
/// mesh order (`index` into m, `tris` their copies), and its edge-connected components
/// (`parts.of[i]` for tris[i]). What surface_pieces (fair.cpp) and Nesting number. O(T).
struct LabelParts {
  std::vector<std::int32_t> index;
  std::vector<meshing::Tri> tris;
  meshing::TriangleComponents parts;
};
inline LabelParts label_parts(const meshing::InterfaceMesh& m, meshing::Label l) {
  LabelParts lp;
  for (std::size_t t = 0; t < m.triangles.size(); ++t)
    if (m.label_back[t] == l || m.label_front[t] == l) {
      lp.index.push_back(static_cast<std::int32_t>(t));
      lp.tris.push_back(m.triangles[t]);
    }
  lp.parts = meshing::triangle_components(lp.tris);
  return lp;
}

/// One undirected edge occurrence: (lo, hi) and the triangle using it.
struct EdgeUse {
  std::int32_t lo, hi, tri;
};

/// All edge uses sorted by (lo, hi): runs of equal (lo, hi) are one edge.
inline std::vector<EdgeUse> edge_uses(const std::vector<meshing::Tri>& t) {
  std::vector<EdgeUse> e;
  e.reserve(3 * t.size());
  for (std::size_t i = 0; i < t.size(); ++i)
    for (int k = 0; k < 3; ++k) {
      const std::int32_t a = t[i][k], b = t[i][(k + 1) % 3];
      e.push_back({std::min(a, b), std::max(a, b), static_cast<std::int32_t>(i)});
    }
  std::sort(e.begin(), e.end(), [](const EdgeUse& x, const EdgeUse& y) {
    return x.lo != y.lo ? x.lo < y.lo : x.hi != y.hi ? x.hi < y.hi : x.tri < y.tri;
  });
  return e;
}

/// Distance from p to triangle (a, b, c) (doubles: a step bound, not a decision).
inline double point_triangle_distance(const Point3& p, const Point3& a, const Point3& b, const Point3& c) {
  const Point3 n = cross(b - a, c - a);
  const double nn = dot(n, n);
  auto seg = [&](const Point3& x, const Point3& y) {
    const Point3 d = y - x;
    const double l2 = dot(d, d);
    const double t = l2 > 0 ? std::clamp(dot(p - x, d) / l2, 0.0, 1.0) : 0.0;
    return norm(p - (x + t * d));
  };
  if (nn > 0) {
    const Point3 q = p - (dot(p - a, n) / nn) * n;  // projection on the plane
    if (dot(cross(b - a, q - a), n) >= 0 && dot(cross(c - b, q - b), n) >= 0 && dot(cross(a - c, q - c), n) >= 0)
      return std::abs(dot(p - a, n)) / std::sqrt(nn);
  }
  return std::min({seg(a, b), seg(b, c), seg(c, a)});
}

/// The smallest angle of triangle (p, q, r) in degrees (doubles: a quality measure).
inline double triangle_min_angle_deg(const Point3& p, const Point3& q, const Point3& r) {
  auto angle = [](const Point3& o, const Point3& a, const Point3& b) {
    const Point3 u = a - o, v = b - o;
    return std::atan2(norm(cross(u, v)), dot(u, v)) * (180.0 / 3.14159265358979323846);
  };
  return std::min({angle(p, q, r), angle(q, r, p), angle(r, p, q)});
}

/// Chunks for a loop of n independent items on `threads` threads (meshing::parallel_for over
/// the chunks, each writing its own results, merged in chunk order): one on one thread or
/// for fewer than 2 × `at_least` items, else at most 16 per thread of at least `at_least`
/// items each. The result of such a loop does not depend on the count.
inline std::size_t chunk_count(std::size_t n, int threads, std::size_t at_least) {
  if (threads <= 1 || n < 2 * at_least) return 1;
  return std::max<std::size_t>(1, std::min<std::size_t>(n / at_least, 16 * static_cast<std::size_t>(threads)));
}

/// Calls f(begin, end) for every run of uses of one edge.
template <class F>
void for_each_edge(const std::vector<EdgeUse>& e, F f) {
  for (std::size_t i = 0; i < e.size();) {
    std::size_t j = i + 1;
    while (j < e.size() && e[j].lo == e[i].lo && e[j].hi == e[i].hi) ++j;
    f(i, j);
    i = j;
  }
}


/// Per vertex: may the exact point it was rounded from lie on the closed known region of
/// some section (see classify_vertices in fair.h)? The point is taken as the box
/// p ± (1 ulp + `slack_mm`) per coordinate. O(V·S) filtered exact tests.
std::vector<char> on_known_regions(const std::vector<Point3>& p, const sections::SectionSet& s,
                                   double slack_mm);

/// Exact side (-1, 0, +1) of a point with respect to the plane of every section of one set:
/// sign of (p - o)·(u × v), interval-filtered, Epeck when the filter fails; appends S values
/// per call. The sections' normals u × v are intervals computed once, one rounding-mode
/// switch per point (not per section), the exact fallback after the rounding mode is
/// restored. The smoothing's side rule calls it per vertex and try (a per-call version was
/// ~6.7% of the frog's fairing; perf 2026-12-14). Keeps a pointer to `s`.
class SectionSides {
 public:
  explicit SectionSides(const sections::SectionSet& s);
  void operator()(const Point3& p, std::vector<std::int8_t>& out) const;  ///< appends S sides

 private:
  const sections::SectionSet* s_;
  std::vector<std::array<double, 6>> normal_;  ///< per section: the interval normal's bounds
};

/// The direction closest to all section normals (the principal eigenvector of Σ n nᵀ over
/// the unit normals; any sign): the common normal of a parallel stack or a sweep of nearly
/// parallel frames, between whose planes the triangles are thin along it. A filter
/// direction for the guard's box search (meshing::find_soup_defects_of), which stays exact
/// whatever it is. None without sections.
std::optional<Vector3> principal_section_normal(const sections::SectionSet& s);

/// Per-label volume keeping (volume.cpp, docs/fairing.md "Volume"): the volumes of the
/// labels != 0 at construction are the targets; `correction` returns the smallest
/// displacement (least squares over the vertices, per coordinate weights `allowed` in
/// {0, 1}: box faces, axis-aligned section planes, fixed vertices) that, added to `step`,
/// gives every label back its target volume to first order. O(T + L^3) per call (L labels).
class VolumeKeeper {
 public:
  VolumeKeeper(const meshing::InterfaceMesh& m, const Point3& centre);
  std::vector<double> volumes(const std::vector<Point3>& p, const meshing::InterfaceMesh& m) const;
  const std::vector<double>& target() const { return target_; }
  std::vector<Point3> correction(const std::vector<Point3>& p, const meshing::InterfaceMesh& m,
                                 const std::vector<Point3>& step,
                                 const std::vector<std::array<double, 3>>& allowed) const;

 private:
  int index(meshing::Label l) const;
  Point3 centre_;
  std::vector<meshing::Label> labels_;
  std::vector<double> target_;
};

/// The target surface (target.cpp, docs/fairing.md "Target surface"): the exact partition
/// rasterised on box_grid(box, spacing) (meshing::rasterize_labels, exact), each label's
/// indicator smoothed with a Gaussian of σ = `sigma_mm` on its own voxel box + 3σ, sampled
/// trilinearly (label 0: 1 − the sum of the others). Cost: one rasterisation + per label
/// O(box voxels · 6σ/spacing); memory 4 bytes per voxel of every label's box.
class SmoothedIndicators {
 public:
  SmoothedIndicators(const meshing::InterfaceMesh& m, const Box3& box, double sigma_mm, double spacing_mm);
  /// out[0] = label 0, out[1 + k] = the k-th label of labels_in(m).
  void values(const Point3& p, std::vector<double>& out) const;
  /// The zero of F_a − F_b nearest to p on the line p + t n (n unit, pointing from a into b),
  /// |t| <= reach, where a and b are the two largest smoothed indicators; none if no such zero.
  std::optional<Point3> zero_along(const Point3& p, const Point3& n, meshing::Label a, meshing::Label b,
                                   double reach) const;
  /// The smoothed indicator of label l at p (0 for a label not in the mesh).
  double value(meshing::Label l, const Point3& p) const;
  double sigma() const { return sigma_; }
  const meshing::VoxelGrid& grid() const { return grid_; }

 private:
  struct Field {
    std::array<int, 3> lo{0, 0, 0}, n{0, 0, 0};  ///< block of the grid: first voxel, size
    std::vector<float> v;                        ///< smoothed indicator on the block
  };
  int index(meshing::Label l) const;
  double sample(const Field& f, const Point3& p) const;
  double sigma_;
  meshing::VoxelGrid grid_;
  std::vector<meshing::Label> labels_;
  std::vector<Field> fields_;
};


/// Nesting guard (nesting.cpp, docs/fairing.md "Guard"): the part of validity that a step's
/// end state alone does not show. The guard's intersection test sees triangles that cross;
/// a surface that passes a whole closed piece smaller than one step (a bubble, a thin
/// shell) crosses nothing at the end, but the piece is then on the wrong side. Per label l
/// (labels_in: not 0, as the validator), the edge-connected components of l's closed
/// surface (the validator's components), grouped until every group has a vertex no other
/// group of l uses (its representative, the smallest such index). A group's signature: the
/// winding number of the rest of l's surface at the representative (exact: a +x ray with a
/// symbolic perturbation, Epick orientation predicates; kTouching if the representative lies
/// on it), then the exact volume sign of each of its components. If the mesh has no
/// intersection and every group keeps its signature, every component keeps its side of
/// every other and its orientation, so the validator's volume check keeps its verdict.
/// Built for one triangulation (rebuild after flips and collapses). Cost per signature: O(T)
/// interval determinants + per triangle a binary search among the G rays sorted by y and a
/// test of those in its y range (O(T log G + the rays in the triangles' y ranges)).
class Nesting {
 public:
  static constexpr std::int64_t kTouching = std::numeric_limits<std::int64_t>::min();
  using Signature = std::vector<std::vector<std::int64_t>>;  ///< per group
  explicit Nesting(const meshing::InterfaceMesh& m);
  Signature signature(const std::vector<Point3>& p) const;
  std::size_t groups() const { return groups_.size(); }
  /// The vertices of group g's triangles.
  const std::vector<std::int32_t>& group_vertices(std::size_t g) const { return groups_[g].vertices; }
  /// Independent of group numbering (for comparing two triangulations): per group (label,
  /// winding, sorted component signs), sorted.
  std::vector<std::vector<std::int64_t>> canonical(const Signature& s) const;

 private:
  struct Group {
    meshing::Label label;
    std::int32_t rep;
    std::vector<std::int32_t> components;  ///< global component indices
    std::vector<std::int32_t> vertices;
  };
  struct Use {
    std::int32_t group, component;
    std::int8_t orientation;  ///< +1: the label is the triangle's back (its normal points out of it)
  };
  std::vector<meshing::Tri> triangles_;
  std::vector<std::vector<Use>> uses_;  ///< per triangle: its (up to two) label surfaces
  std::vector<meshing::VolumeTerm> terms_;  ///< uses_ flattened for meshing::volume_signs
  std::vector<Group> groups_;
  std::size_t component_count_ = 0;
};


/// Edge flips of the remeshing (remesh.cpp, fair.h FairOptions::remesh): up to `passes`
/// passes; each flips, worst first, independent edges inside one interface patch whose flip
/// raises the smaller minimum angle of their two triangles (both pairs bending less than
/// `max_normal_deg`), never an edge with both ends on a section's known region, a box edge,
/// or a quad with vertices on both sides of a section plane (`side0`: V × S exact sides); a
/// coplanar quad must be strictly convex. The pass's new triangles are checked with the
/// validator's predicate (meshing::find_soup_defects_of); flips in a defect are undone until
/// none is left, so a valid mesh stays valid. Vertices are never moved. Returns the flips
/// kept; `undone` (optional) counts those taken back; `thin_axis`: the check's filter
/// direction (principal_section_normal). Cost per pass: O(T log T) + the check. `threads`:
/// the triangles' smallest angles and the candidate flips per edge run on the pool (in
/// chunks, merged in chunk order: the same flips on any count).
std::size_t flip_edges(meshing::InterfaceMesh& m, const std::vector<VertexConstraint>& c,
                       const std::vector<std::int8_t>& side0, std::size_t S, double max_normal_deg,
                       int passes, std::size_t* undone, const std::optional<Vector3>& thin_axis, int threads = 1);

/// Short-edge collapses of the remeshing (remesh.cpp): up to `passes` passes; each collapses,
/// worst first, independent shortest edges (u, w) of triangles whose smallest angle is below
/// `below_deg`, u removed and its triangles given to w, which keeps its position: only when
/// u is free (not fixed, not on a junction curve or a box face, on no section plane), a
/// manifold vertex of one patch, the link condition holds (u and w share exactly the two
/// vertices opposite their edge), no section plane separates two vertices of u's star,
/// `may_replace(u, fan, slack)` (the displacement bound: the new fan comes within u's allowed
/// ball's radius + slack of its centre; slack = `slack_fraction` × |u − w| when |u − w| ≤
/// `short_fraction` × the median edge length, else 0), no new triangle lies on a box
/// face or turns more than `max_normal_deg` from the one it replaces, and the new fan has
/// fewer triangles below `below_deg` than the star and a smallest angle not below the star's. Guarded like flip_edges. The removed vertex
/// stays in `m.vertices`, referenced by no triangle; triangles are renumbered. `threads`: the
/// triangles' smallest angles on the pool (written per triangle).
std::size_t collapse_edges(meshing::InterfaceMesh& m, const std::vector<VertexConstraint>& c,
                           const std::vector<std::int8_t>& side0, std::size_t S,
                           const std::function<bool(std::int32_t, const std::vector<meshing::Tri>&, double)>& may_replace,
                           double below_deg, double short_fraction, double slack_fraction, double max_normal_deg,
                           int passes,
                           std::size_t* undone, const std::optional<Vector3>& thin_axis, int threads = 1);

}  // namespace xsect::fairing::detail
