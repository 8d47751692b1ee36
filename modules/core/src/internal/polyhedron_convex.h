#pragma once
// PRIVATE to xsect::core. Exact convex polyhedra for repeated clipping by planes
// (DESIGN.md §3 step 2), and the table of distinct planes they are bounded by.
//
// Representation: every face is a cyclic vertex list (counter-clockwise seen from outside)
// on a plane of a shared PlaneTable; every vertex is computed once, from three planes of
// that table (never from earlier points, so constructions never chain). A vertex appears
// in the loop of every face it lies on (no T-vertices inside one polyhedron).
#include <CGAL/Bbox_3.h>
#include <gmpxx.h>

#include <array>
#include <cstdint>
#include <map>
#include <optional>
#include <unordered_map>
#include <utility>
#include <vector>

#include "internal/pieces.h"

namespace xsect::core::internal {

/// A plane of the table with an orientation: `flip` = use the opposite of the canonical
/// plane. As a halfspace it means the closed negative side of the oriented plane.
struct OrientedPlane {
  int id = -1;
  bool flip = false;
};

/// Distinct geometric planes, each stored once in canonical form (primitive integer
/// coefficients, the first nonzero of a, b, c positive), so two faces lie on the same plane
/// iff they have the same id.
/// intern() evaluates the plane exactly once; the stored planes are lazy leaves holding
/// their exact canonical coefficients, so later exact fallbacks (vertices, side tests) never
/// re-evaluate how a plane was constructed.
/// Cost: intern() is one exact evaluation of `p` plus O(log #planes) comparisons of exact
/// rationals. Not thread-safe for intern(); plane() is safe for concurrent readers.
class PlaneTable {
 public:
  /// Id and orientation of `p`. \pre p is a proper plane (a, b, c not all zero).
  OrientedPlane intern(const K::Plane_3& p) { return intern(CGAL::exact(p)); }
  /// The same for an exact plane (no lazy expression to evaluate).
  OrientedPlane intern(const K::Exact_kernel::Plane_3& e);
  /// The same for integer coefficients (a, b, c, d) (any scale, not all of a, b, c zero):
  /// no rational arithmetic at all.
  OrientedPlane intern_integers(std::array<mpz_class, 4> coefficients);
  const K::Plane_3& canonical(int id) const { return planes_[id]; }
  /// The canonical coefficients (a, b, c, d) as the primitive integers they are.
  const std::array<mpz_class, 4>& integer(int id) const { return integers_[std::size_t(id)]; }
  /// The oriented plane (its negative side is the halfspace `h`).
  const K::Plane_3& oriented(OrientedPlane h) const {
    return h.flip ? opposite_[h.id] : planes_[h.id];
  }
  std::size_t size() const { return planes_.size(); }

 private:
  using EFT = K::Exact_kernel::FT;
  std::vector<K::Plane_3> planes_, opposite_;
  std::vector<std::array<mpz_class, 4>> integers_;
  /// Hash of a canonical (primitive integer) coefficient vector: its low limbs and sizes.
  struct IntegerHash {
    std::size_t operator()(const std::array<mpz_class, 4>& k) const {
      std::size_t h = 0x9E3779B97F4A7C15ull;
      for (const mpz_class& x : k) {
        const std::size_t low = mpz_size(x.get_mpz_t()) ? std::size_t(mpz_getlimbn(x.get_mpz_t(), 0)) : 0;
        h = (h ^ (low + std::size_t(std::int64_t(x.get_mpz_t()->_mp_size)) * 0x100000001B3ull)) * 0x9E3779B97F4A7C15ull;
      }
      return h ^ (h >> 29);
    }
  };
  // Canonical integer coefficients -> id (a hash map: an ordered map compared rationals
  // lexicographically, O(log n) exact comparisons per intern on the diagram's serial path).
  std::unordered_map<std::array<mpz_class, 4>, int, IntegerHash> index_;
};

struct PolyFace {
  OrientedPlane plane;     ///< outward: the polyhedron is on the negative side
  std::vector<int> loop;   ///< vertex indices, counter-clockwise seen from outside
};

/// The ids of three independent planes of a PlaneTable whose intersection is a vertex.
using VertexPlanes = std::array<int, 3>;

/// Exact side of the vertex `v` (the intersection of the planes `def`) w.r.t. the oriented
/// plane h: -1 negative, 0 on, +1 positive (the sign of H at v, like Plane_3::oriented_side).
/// A plane among `def` is 0 without any arithmetic; else an interval filter on the lazy
/// approximation of `v`; else the exact sign of integer determinants of the canonical
/// coefficients, sign(det[p; q; r; h]) * sign(det[n_p; n_q; n_r]) (mpz: no rationals, no
/// gcd, and never the exact value of `v`). A fourth plane through v gives 0 exactly.
int vertex_side(const K::Point_3& v, const VertexPlanes& def, OrientedPlane h, const PlaneTable& t);

/// Sides (-1, 0, +1) of all `points` w.r.t. the oriented plane h into `sides`; returns
/// {some negative, some positive}. With `def` of the same size (defining planes), by
/// vertex_side (one rounding-mode switch for the loop); else by the points' exact
/// predicates. Shared by clip() and the interface overlay's polygon clip.
std::pair<bool, bool> vertex_sides(const std::vector<K::Point_3>& points,
                                   const std::vector<VertexPlanes>& def, OrientedPlane h,
                                   const PlaneTable& t, std::vector<signed char>& sides);

/// Integer coefficients (a, b, c, d) of an exact plane: its rationals times the lcm of their
/// denominators (same plane, same orientation; not reduced by their gcd).
std::array<mpz_class, 4> integer_coefficients(const K::Exact_kernel::Plane_3& e);
/// The same for four rationals q: q_i times l (the lcm of their denominators, > 0), as
/// integers; `scale` (optional) receives l.
std::array<mpz_class, 4> integer_coefficients(const std::array<K::Exact_kernel::FT, 4>& q, mpz_class* scale = nullptr);

/// Homogeneous integer coordinates (x, y, z, w) of the intersection of the planes `def`,
/// point = (x/w, y/w, z/w): the cofactors of a free fourth row in det[p; q; r; s] (so the
/// side of the point w.r.t. a plane s is sign(s . (x, y, z, w)) * sign(w)). w = 0 iff the
/// three normals are dependent. Not normalised (no gcd): ~4 3x3 determinants in mpz.
std::array<mpz_class, 4> homogeneous_point(const VertexPlanes& def, const PlaneTable& t);

/// The intersection point of three independent planes of `t`, as a lazy point whose exact
/// value, when some predicate needs it, is computed by Cramer's rule on the planes' integer
/// coefficients (mpz determinants, then one rational division per coordinate) instead of
/// CGAL's rational plane-plane-line route. Its approximation is the interval Cramer
/// solution (or the exact value's, when the interval determinant is not sign-definite).
/// \pre the three planes meet in one point (checked exactly).
K::Point_3 three_plane_point(const VertexPlanes& def, const PlaneTable& t);

/// The bounding box of the interval approximation of `v` (conservative: holds the exact
/// point). Read directly from the stored intervals: Point_3::bbox() of the lazy kernel
/// switches the FPU rounding mode on every call, which cost more than the rest of the merge
/// index (measured: 1.6 µs per face of the oblique 40-plane set).
inline CGAL::Bbox_3 approx_bbox(const K::Point_3& v) {
  const auto& a = CGAL::approx(v);
  return CGAL::Bbox_3(a.x().inf(), a.y().inf(), a.z().inf(), a.x().sup(), a.y().sup(), a.z().sup());
}

/// A bounded, full-dimensional convex polyhedron.
struct ConvexPolyhedron {
  std::vector<K::Point_3> vertices;
  /// Defining planes of each vertex (same size as `vertices`; clip() and
  /// make_box_polyhedron() fill it). Empty for a polyhedron built otherwise: the side tests
  /// then use the points' exact predicates.
  std::vector<VertexPlanes> vplanes;
  std::vector<PolyFace> faces;
  CGAL::Bbox_3 bbox;  ///< conservative (interval) bounding box of the vertices

  void update_bbox();
};

/// The box as a polyhedron; its six planes are interned in `t` (outward orientation).
/// `face_planes` receives them in the order x-min, x-max, y-min, y-max, z-min, z-max.
ConvexPolyhedron make_box_polyhedron(const Box3& box, PlaneTable& t,
                                     std::vector<OrientedPlane>* face_planes = nullptr);

/// Result of clipping P by the halfspace h: `inside` = P ∩ h, `outside` = closure of
/// P \ h. A part is set only when it is full-dimensional.
struct ClipResult {
  std::optional<ConvexPolyhedron> inside, outside;
  bool split() const { return inside && outside; }
};

/// Exact clip of `p` by halfspace `h`. Cost: O(#vertices) exact orientation tests (filtered)
/// plus, when split, one three-plane intersection per crossing edge and O(E log E)
/// bookkeeping. The parts keep the vertex/face invariants of ConvexPolyhedron.
/// `with_outside` = false: only `inside` is built (the same as with true; `outside` stays
/// unset), for callers that discard the rest.
ClipResult clip(const ConvexPolyhedron& p, OrientedPlane h, const PlaneTable& t, bool with_outside = true);

/// Side of all vertices of `p` w.r.t. the oriented plane: returns -1 if every vertex is on
/// the closed negative side, +1 if every vertex is on the closed positive side, 0 if both
/// sides hold vertices strictly. (-1 and +1 both possible only for a flat input.)
int side_of(const ConvexPolyhedron& p, const K::Plane_3& plane);

/// -1 if `p` has a face on h's plane with h's orientation (p is on h's negative side),
/// +1 if it has one with the opposite orientation, 0 if no face of p lies on h's plane.
/// O(#faces) id comparisons, no predicate.
int face_side(const ConvexPolyhedron& p, OrientedPlane h);

/// side_of for a plane of the table: face_side first (no predicate, no exact evaluation
/// of the vertices on a shared plane), else the vertex side tests. Same result.
int side_of(const ConvexPolyhedron& p, OrientedPlane h, const PlaneTable& t);

/// Exact volume (for tests and checks).
FT volume(const ConvexPolyhedron& p);

/// Checks the invariants (closed, each directed edge once, convex, outward loops).
/// O(F·V) exact predicates: for tests and debugging only.
bool is_valid(const ConvexPolyhedron& p, const PlaneTable& t);

}  // namespace xsect::core::internal
