// Exact convex polyhedra and their clipping by planes (internal/polyhedron_convex.h).
#include <CGAL/intersections.h>
#include <gmpxx.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <memory>
#include <optional>
#include <type_traits>
#include <unordered_map>

#include "internal/polyhedron_convex.h"
#include "xsect/common/errors.h"

namespace xsect::core::internal {

std::array<mpz_class, 4> integer_coefficients(const std::array<K::Exact_kernel::FT, 4>& q, mpz_class* scale) {
  mpz_class l = 1;
  for (const auto& x : q) mpz_lcm(l.get_mpz_t(), l.get_mpz_t(), x.get_den_mpz_t());
  std::array<mpz_class, 4> out;
  for (std::size_t i = 0; i < 4; ++i) out[i] = q[i].get_num() * (l / q[i].get_den());
  if (scale) *scale = std::move(l);
  return out;
}

std::array<mpz_class, 4> integer_coefficients(const K::Exact_kernel::Plane_3& e) {
  return integer_coefficients(std::array<K::Exact_kernel::FT, 4>{e.a(), e.b(), e.c(), e.d()});
}

OrientedPlane PlaneTable::intern(const K::Exact_kernel::Plane_3& e) {
  // (The integer vector is a positive multiple of e's coefficients: the same plane, the
  // same orientation.)
  return intern_integers(integer_coefficients(e));
}

OrientedPlane PlaneTable::intern_integers(std::array<mpz_class, 4> key) {
  using EK = K::Exact_kernel;
  static_assert(std::is_same_v<EFT, mpq_class>, "the exact kernel's FT is expected to be mpq_class");
  // Canonical form: the primitive integer coefficient vector with a positive leading
  // coefficient. Integer coefficients spare later exact work (three-plane vertices, side
  // tests) much of the rational normalisation (gcds) of the exact fallbacks.
  int lead = -1;
  for (int i = 0; i < 3 && lead < 0; ++i)
    if (sgn(key[std::size_t(i)]) != 0) lead = i;
  XSECT_CHECK(lead >= 0, "degenerate plane (zero normal)");
  const bool flip = sgn(key[std::size_t(lead)]) < 0;
  mpz_class g = 0;
  for (const mpz_class& x : key) mpz_gcd(g.get_mpz_t(), g.get_mpz_t(), x.get_mpz_t());
  if (flip) g = -g;
  for (mpz_class& x : key) mpz_divexact(x.get_mpz_t(), x.get_mpz_t(), g.get_mpz_t());
  auto it = index_.find(key);
  if (it != index_.end()) return {it->second, flip};
  const int id = static_cast<int>(planes_.size());
  // Lazy leaves from the exact values (K::Plane_3::Rep = Lazy: one node, exact known).
  const EK::Plane_3 canon{EFT(key[0]), EFT(key[1]), EFT(key[2]), EFT(key[3])};
  planes_.emplace_back(K::Plane_3::Rep(canon));
  opposite_.emplace_back(K::Plane_3::Rep(canon.opposite()));
  integers_.push_back(key);
  index_.emplace(std::move(key), id);
  return {id, flip};
}

std::array<mpz_class, 4> homogeneous_point(const VertexPlanes& def, const PlaneTable& t) {
  const auto &P = t.integer(def[0]), &Q = t.integer(def[1]), &R = t.integer(def[2]);
  // Cofactor of column j in the 4x4 determinant with the fourth row free:
  // h_j = (-1)^(j+3) det of rows P, Q, R without column j (j = 0..3), each expanded along
  // P against the 2x2 minors of Q, R (six minors, each shared by two cofactors).
  thread_local mpz_class m[4][4], tmp;
  for (int i = 0; i < 4; ++i)
    for (int j = i + 1; j < 4; ++j) {
      mpz_mul(m[i][j].get_mpz_t(), Q[std::size_t(i)].get_mpz_t(), R[std::size_t(j)].get_mpz_t());
      mpz_mul(tmp.get_mpz_t(), Q[std::size_t(j)].get_mpz_t(), R[std::size_t(i)].get_mpz_t());
      mpz_sub(m[i][j].get_mpz_t(), m[i][j].get_mpz_t(), tmp.get_mpz_t());
    }
  // Accumulated in a reused temporary, then copied once (one allocation of the final size
  // per coordinate instead of a reallocation per growing partial sum).
  thread_local mpz_class acc;
  std::array<mpz_class, 4> h;
  auto det3 = [&](mpz_class& out, int c0, int c1, int c2, bool negate) {
    mpz_mul(acc.get_mpz_t(), P[std::size_t(c0)].get_mpz_t(), m[c1][c2].get_mpz_t());
    mpz_submul(acc.get_mpz_t(), P[std::size_t(c1)].get_mpz_t(), m[c0][c2].get_mpz_t());
    mpz_addmul(acc.get_mpz_t(), P[std::size_t(c2)].get_mpz_t(), m[c0][c1].get_mpz_t());
    if (negate) mpz_neg(acc.get_mpz_t(), acc.get_mpz_t());
    out = acc;
  };
  det3(h[0], 1, 2, 3, true);
  det3(h[1], 0, 2, 3, false);
  det3(h[2], 0, 1, 3, true);
  det3(h[3], 0, 1, 2, false);
  return h;
}

namespace {

using LazyPoint = K::Point_3::Rep;  // CGAL::Lazy<approximate point, exact point, E2A>
using EPoint = K::Exact_kernel::Point_3;
using EFT = K::Exact_kernel::FT;

/// Homogeneous integer coordinates (x, y, z, w) of the intersection of three planes with
/// integer coefficients (canonical planes of the table: the exact mpq values have
/// denominator 1): Cramer's rule as in CGAL's intersection_point, in mpz.
EPoint cramer_exact(const std::array<const K::Exact_kernel::Plane_3*, 3>& pl) {
  // rep().a() etc. return references (Plane_3::a() returns the kernel functor's copy).
  auto num = [](const EFT& x) -> const mpz_class& { return x.get_num(); };
  const auto &r0 = pl[0]->rep(), &r1 = pl[1]->rep(), &r2 = pl[2]->rep();
  const mpz_class &m00 = num(r0.a()), &m01 = num(r0.b()), &m02 = num(r0.c());
  const mpz_class &m10 = num(r1.a()), &m11 = num(r1.b()), &m12 = num(r1.c());
  const mpz_class &m20 = num(r2.a()), &m21 = num(r2.b()), &m22 = num(r2.c());
  const mpz_class b0 = -num(r0.d()), b1 = -num(r1.d()), b2 = -num(r2.d());
  const mpz_class minor0 = m00 * m11 - m10 * m01, minor1 = m00 * m21 - m20 * m01,
                  minor2 = m10 * m21 - m20 * m11;
  const mpz_class den = minor0 * m22 - minor1 * m12 + minor2 * m02;
  XSECT_CHECK(den != 0, "vertex defined by three dependent planes");
  const mpz_class num3 = minor0 * b2 - minor1 * b1 + minor2 * b0;
  const mpz_class minor3 = b0 * m12 - b1 * m02, minor4 = b0 * m22 - b2 * m02,
                  minor5 = b1 * m22 - b2 * m12;
  const mpz_class num1 = -minor3 * m21 + minor4 * m11 - minor5 * m01;
  const mpz_class num2 = minor3 * m20 - minor4 * m10 + minor5 * m00;
  auto ratio = [&den](const mpz_class& n) {
    EFT q(n, den);
    q.canonicalize();  // the one gcd per coordinate
    return q;
  };
  return EPoint(ratio(num1), ratio(num2), ratio(num3));
}

/// Sign of S · x for integer vectors S (a table plane's coefficients, as its interval
/// approximation) and x (a point's homogeneous coordinates), if an interval evaluation
/// decides it, else 0: x is scaled by one common power of two (so the products stay in
/// the double range) from mpz_get_d_2exp, which truncates each mantissa to 53 bits (bit
/// manipulation, independent of the FPU rounding mode): |x_i| = (|m_i| + r) 2^(e_i) with
/// 0 <= r < 2^-53, |m_i| in [0.5, 1), so [|m_i|, |m_i| + 2^-52] 2^(e_i - emax) holds the
/// scaled value. Far tighter than the lazy interval Cramer box of a nearly dependent
/// triple; computed on the fly (storing the intervals cost 6% peak memory at 100 oblique
/// sections). \pre the rounding mode is set for intervals.
int scaled_sign(const CGAL::Interval_nt<false>* S, const std::array<mpz_class, 4>& x) {
  using IA = CGAL::Interval_nt<false>;
  long e[4] = {0, 0, 0, 0}, emax = std::numeric_limits<long>::min();
  double m[4];
  for (int i = 0; i < 4; ++i) {
    m[i] = mpz_get_d_2exp(&e[i], x[std::size_t(i)].get_mpz_t());
    if (m[i] != 0) emax = std::max(emax, e[i]);
  }
  IA sum = 0;
  for (int i = 0; i < 4; ++i) {
    if (m[i] == 0) continue;
    const long d = e[i] - emax;  // <= 0
    const double am = std::abs(m[i]);
    double lo = 0, hi = std::numeric_limits<double>::min();
    if (d > -1000) {  // 2^d is a normal double, the products exact (am +- 2^-52 is exact)
      const std::uint64_t bits = std::uint64_t(1023 + d) << 52;
      double p2;
      std::memcpy(&p2, &bits, sizeof p2);
      lo = (am - 0x1p-52) * p2;
      hi = (am + 0x1p-52) * p2;
    }
    sum += S[i] * (m[i] > 0 ? IA(lo, hi) : IA(-hi, -lo));
  }
  if (sum.inf() > 0) return 1;
  if (sum.sup() < 0) return -1;
  return 0;
}

/// A lazy point that knows its three planes (CGAL's Lazy_rep, like the kernel's own
/// construction nodes, but with an integer exact evaluation; see three_plane_point).
class ThreePlanePointRep final : public LazyPoint::Self_rep {
  using Base = LazyPoint::Self_rep;
  mutable std::array<K::Plane_3, 3> planes_;
  // (x, y, z, w) as integers, point = (x/w, y/w, z/w); allocated only for the points that
  // need an exact side test (most never do: memory). Published by compare-and-swap, not
  // std::call_once: glibc's call_once slow path makes a futex system call per object.
  mutable std::atomic<std::array<mpz_class, 4>*> homogeneous_{nullptr};

 public:
  ~ThreePlanePointRep() override { delete homogeneous_.load(std::memory_order_acquire); }

  /// Homogeneous integer coordinates from the defining planes `def` (the cofactors of a
  /// fourth row in det[p; q; r; s]), computed once per point (two threads may both compute
  /// it; one result is kept): each later exact side test is a scaled interval dot product
  /// (scaled_sign), and four integer products only where that does not decide. Thread-safe.
  const std::array<mpz_class, 4>& homogeneous(const VertexPlanes& def, const PlaneTable& t) const {
    if (auto* h = homogeneous_.load(std::memory_order_acquire)) return *h;
    auto mine = std::make_unique<std::array<mpz_class, 4>>(homogeneous_point(def, t));
    std::array<mpz_class, 4>* expected = nullptr;
    if (homogeneous_.compare_exchange_strong(expected, mine.get(), std::memory_order_acq_rel))
      return *mine.release();
    return *expected;  // another thread won; ours is freed
  }
  ThreePlanePointRep(const LazyPoint::AT& approx, std::array<K::Plane_3, 3> planes)
      : Base(approx), planes_(std::move(planes)) {
    this->set_depth(1);
  }
  void update_exact() const override {
    auto* p = new typename Base::Indirect(cramer_exact(
        {&CGAL::exact(planes_[0]), &CGAL::exact(planes_[1]), &CGAL::exact(planes_[2])}));
    this->set_at(p);  // the approximation of the exact value (tighter)
    this->set_ptr(p);
    planes_ = {};  // like CGAL's nodes: the exact value no longer needs the DAG
  }
};

}  // namespace

K::Point_3 three_plane_point(const VertexPlanes& def, const PlaneTable& t) {
  std::array<K::Plane_3, 3> pl = {t.canonical(def[0]), t.canonical(def[1]), t.canonical(def[2])};
  using IA = CGAL::Interval_nt<false>;
  std::optional<LazyPoint::AT> approx;
  {
    CGAL::Protect_FPU_rounding<true> guard;
    const auto &p0 = CGAL::approx(pl[0]), &p1 = CGAL::approx(pl[1]), &p2 = CGAL::approx(pl[2]);
    const IA minor0 = p0.a() * p1.b() - p1.a() * p0.b(), minor1 = p0.a() * p2.b() - p2.a() * p0.b(),
             minor2 = p1.a() * p2.b() - p2.a() * p1.b();
    const IA den = minor0 * p2.c() - minor1 * p1.c() + minor2 * p0.c();
    if (den.inf() > 0 || den.sup() < 0) {
      const IA b0 = -p0.d(), b1 = -p1.d(), b2 = -p2.d();
      const IA num3 = minor0 * b2 - minor1 * b1 + minor2 * b0;
      const IA minor3 = b0 * p1.c() - b1 * p0.c(), minor4 = b0 * p2.c() - b2 * p0.c(),
               minor5 = b1 * p2.c() - b2 * p1.c();
      const IA num1 = -minor3 * p2.b() + minor4 * p1.b() - minor5 * p0.b();
      const IA num2 = minor3 * p2.a() - minor4 * p1.a() + minor5 * p0.a();
      approx.emplace(num1 / den, num2 / den, num3 / den);
    }
  }
  if (!approx)  // interval determinant not sign-definite: evaluate now (checks it is nonzero)
    return K::Point_3(LazyPoint(cramer_exact({&CGAL::exact(pl[0]), &CGAL::exact(pl[1]), &CGAL::exact(pl[2])})));
  return K::Point_3(LazyPoint(new ThreePlanePointRep(*approx, std::move(pl))));
}

void ConvexPolyhedron::update_bbox() {
  XSECT_CHECK(!vertices.empty(), "empty polyhedron");
  bbox = approx_bbox(vertices[0]);
  for (const auto& v : vertices) bbox += approx_bbox(v);
}

ConvexPolyhedron make_box_polyhedron(const Box3& box, PlaneTable& t,
                                     std::vector<OrientedPlane>* face_planes) {
  ConvexPolyhedron p;
  const double lo[3] = {box.min.x, box.min.y, box.min.z};
  const double hi[3] = {box.max.x, box.max.y, box.max.z};
  for (int i = 0; i < 8; ++i)
    p.vertices.emplace_back((i & 1) ? hi[0] : lo[0], (i & 2) ? hi[1] : lo[1],
                            (i & 4) ? hi[2] : lo[2]);
  // Loops counter-clockwise seen from outside (outward normal by the right-hand rule).
  const int loops[6][4] = {{0, 4, 6, 2}, {1, 3, 7, 5}, {0, 1, 5, 4},
                           {2, 6, 7, 3}, {0, 2, 3, 1}, {4, 5, 7, 6}};
  if (face_planes) face_planes->clear();
  p.vplanes.resize(8);
  for (int f = 0; f < 6; ++f) {
    const int axis = f / 2;
    const bool is_max = f % 2;
    FT a[3] = {0, 0, 0};
    a[axis] = is_max ? 1 : -1;  // outward normal
    const FT d = is_max ? FT(-hi[axis]) : FT(lo[axis]);
    const OrientedPlane op = t.intern(K::Plane_3(a[0], a[1], a[2], d));
    if (face_planes) face_planes->push_back(op);
    p.faces.push_back({op, {loops[f][0], loops[f][1], loops[f][2], loops[f][3]}});
    // Vertex i lies on the min or max plane of each axis, by bit `axis` of i.
    for (int i = 0; i < 8; ++i)
      if (((i >> axis) & 1) == int(is_max)) p.vplanes[std::size_t(i)][std::size_t(axis)] = op.id;
  }
  p.update_bbox();
  return p;
}

int face_side(const ConvexPolyhedron& p, OrientedPlane h) {
  for (const auto& f : p.faces)
    if (f.plane.id == h.id) return f.plane.flip == h.flip ? -1 : 1;
  return 0;
}

namespace {

using IA = CGAL::Interval_nt<false>;  // callers protect the rounding mode

/// 2x2 minor of rows u, v at columns i, j: u_i v_j - u_j v_i (into `out`).
void minor2(mpz_class& out, const std::array<mpz_class, 4>& u, const std::array<mpz_class, 4>& v,
            int i, int j, mpz_class& tmp) {
  mpz_mul(out.get_mpz_t(), u[i].get_mpz_t(), v[j].get_mpz_t());
  mpz_mul(tmp.get_mpz_t(), u[j].get_mpz_t(), v[i].get_mpz_t());
  mpz_sub(out.get_mpz_t(), out.get_mpz_t(), tmp.get_mpz_t());
}

/// sign(det[p; q; r; s]) * sign(det of the normals of p, q, r): the side of the point
/// p ∩ q ∩ r w.r.t. s (its homogeneous coordinates are the cofactors of s's row, the
/// last one being the normals' determinant).
int exact_vertex_side(const K::Point_3& v, const VertexPlanes& def, OrientedPlane h,
                      const PlaneTable& t) {
  // The handle's rep pointer (CGAL::Lazy::ptr() is private; Handle exposes the pointer as
  // for_compact_container()).
  const auto* base = static_cast<const CGAL::Rep*>(static_cast<const CGAL::Handle&>(v).for_compact_container());
  if (const auto* rep = dynamic_cast<const ThreePlanePointRep*>(base)) {
    // A point of ours: its cached homogeneous coordinates (computed once per point), first
    // as scaled intervals (the fan's vertices lie within the lazy interval width of many
    // planes they are not on: this decides most of them), then exactly.
    const auto& x = rep->homogeneous(def, t);
    const int w = mpz_sgn(x[3].get_mpz_t());
    XSECT_CHECK(w != 0, "vertex defined by three dependent planes");
    // Only where the lazy box is loose (relative width > 2^-44: a nearly dependent triple,
    // as near the fan's common axis): elsewhere the scaled intervals would not decide more
    // than the box did (measured: on the oblique sets most of these tests are of points on
    // the plane, and the filter cost more than it saved).
    const auto& a = CGAL::approx(v);
    auto loose = [](const IA& c) {
      return c.sup() - c.inf() > std::max(std::abs(c.inf()), std::abs(c.sup())) * 0x1p-44;
    };
    if (loose(a.x()) || loose(a.y()) || loose(a.z())) {
      const auto& H = CGAL::approx(t.canonical(h.id));  // holds the exact integers
      const IA S[4] = {H.a(), H.b(), H.c(), H.d()};
      if (const int sg = scaled_sign(S, x); sg != 0) return (h.flip ? -1 : 1) * sg * w;
    }
    const auto& S = t.integer(h.id);
    thread_local mpz_class acc, tmp;
    mpz_mul(acc.get_mpz_t(), S[0].get_mpz_t(), x[0].get_mpz_t());
    for (int i = 1; i < 4; ++i) {
      mpz_mul(tmp.get_mpz_t(), S[i].get_mpz_t(), x[i].get_mpz_t());
      mpz_add(acc.get_mpz_t(), acc.get_mpz_t(), tmp.get_mpz_t());
    }
    return (h.flip ? -1 : 1) * mpz_sgn(acc.get_mpz_t()) * w;
  }
  // Reused temporaries (no allocation once grown); one set per thread.
  thread_local mpz_class a[6], b[6], d4, w, tmp, tmp2;
  const auto &P = t.integer(def[0]), &Q = t.integer(def[1]), &R = t.integer(def[2]),
             &S = t.integer(h.id);
  // Laplace expansion along rows (P, Q) | (R, S); column pairs and complementary pairs.
  static constexpr int pairs[6][2] = {{0, 1}, {0, 2}, {0, 3}, {1, 2}, {1, 3}, {2, 3}};
  static constexpr int sign[6] = {1, -1, 1, 1, -1, 1};
  for (int k = 0; k < 6; ++k) {
    minor2(a[k], P, Q, pairs[k][0], pairs[k][1], tmp);
    minor2(b[k], R, S, pairs[5 - k][0], pairs[5 - k][1], tmp);
  }
  d4 = 0;
  for (int k = 0; k < 6; ++k) {
    mpz_mul(tmp.get_mpz_t(), a[k].get_mpz_t(), b[k].get_mpz_t());
    if (sign[k] > 0) mpz_add(d4.get_mpz_t(), d4.get_mpz_t(), tmp.get_mpz_t());
    else mpz_sub(d4.get_mpz_t(), d4.get_mpz_t(), tmp.get_mpz_t());
  }
  const int s4 = mpz_sgn(d4.get_mpz_t());
  if (s4 == 0) return 0;
  // det of the normals: R's row expanded against the (P, Q) minors of columns (1,2), (0,2), (0,1).
  mpz_mul(w.get_mpz_t(), R[0].get_mpz_t(), a[3].get_mpz_t());
  mpz_mul(tmp2.get_mpz_t(), R[1].get_mpz_t(), a[1].get_mpz_t());
  mpz_sub(w.get_mpz_t(), w.get_mpz_t(), tmp2.get_mpz_t());
  mpz_mul(tmp2.get_mpz_t(), R[2].get_mpz_t(), a[0].get_mpz_t());
  mpz_add(w.get_mpz_t(), w.get_mpz_t(), tmp2.get_mpz_t());
  const int s3 = mpz_sgn(w.get_mpz_t());
  XSECT_CHECK(s3 != 0, "vertex defined by three dependent planes");
  return (h.flip ? -1 : 1) * s4 * s3;
}

int vertex_side_unprotected(const K::Point_3& v, const VertexPlanes& def, OrientedPlane h,
                            const PlaneTable& t) {
  if (def[0] == h.id || def[1] == h.id || def[2] == h.id) return 0;
  const auto& H = CGAL::approx(t.canonical(h.id));
  const auto& x = CGAL::approx(v);
  const IA s = H.a() * x.x() + H.b() * x.y() + H.c() * x.z() + H.d();
  const int sg = h.flip ? -1 : 1;
  if (s.inf() > 0) return sg;
  if (s.sup() < 0) return -sg;
  return exact_vertex_side(v, def, h, t);
}

}  // namespace

int vertex_side(const K::Point_3& v, const VertexPlanes& def, OrientedPlane h, const PlaneTable& t) {
  CGAL::Protect_FPU_rounding<true> guard;
  return vertex_side_unprotected(v, def, h, t);
}

std::pair<bool, bool> vertex_sides(const std::vector<K::Point_3>& points,
                                   const std::vector<VertexPlanes>& def, OrientedPlane h,
                                   const PlaneTable& t, std::vector<signed char>& sides) {
  const std::size_t n = points.size();
  sides.assign(n, 0);
  bool neg = false, pos = false;
  if (def.size() == n) {
    CGAL::Protect_FPU_rounding<true> guard;
    for (std::size_t i = 0; i < n; ++i) {
      sides[i] = static_cast<signed char>(vertex_side_unprotected(points[i], def[i], h, t));
      neg |= sides[i] < 0;
      pos |= sides[i] > 0;
    }
  } else {
    const K::Plane_3& H = t.oriented(h);
    for (std::size_t i = 0; i < n; ++i) {
      const CGAL::Oriented_side o = H.oriented_side(points[i]);
      sides[i] = o == CGAL::ON_NEGATIVE_SIDE ? -1 : (o == CGAL::ON_POSITIVE_SIDE ? 1 : 0);
      neg |= sides[i] < 0;
      pos |= sides[i] > 0;
    }
  }
  return {neg, pos};
}

int side_of(const ConvexPolyhedron& p, OrientedPlane h, const PlaneTable& t) {
  const int f = face_side(p, h);
  if (f != 0) return f;
  if (p.vplanes.size() != p.vertices.size()) return side_of(p, t.oriented(h));
  CGAL::Protect_FPU_rounding<true> guard;
  bool neg = false, pos = false;
  for (std::size_t i = 0; i < p.vertices.size(); ++i) {
    const int s = vertex_side_unprotected(p.vertices[i], p.vplanes[i], h, t);
    neg |= s < 0;
    pos |= s > 0;
    if (neg && pos) return 0;
  }
  return pos ? 1 : -1;
}

int side_of(const ConvexPolyhedron& p, const K::Plane_3& plane) {
  bool neg = false, pos = false;
  for (const auto& v : p.vertices) {
    const CGAL::Oriented_side s = plane.oriented_side(v);
    if (s == CGAL::ON_NEGATIVE_SIDE) neg = true;
    else if (s == CGAL::ON_POSITIVE_SIDE) pos = true;
    if (neg && pos) return 0;
  }
  return pos ? 1 : -1;
}

namespace {

std::uint64_t edge_key(int a, int b) {
  return (static_cast<std::uint64_t>(static_cast<std::uint32_t>(a)) << 32) |
         static_cast<std::uint32_t>(b);
}

/// The vertices of a clip: those of the input polyhedron (ids < base.size()), then the cut
/// points. Ids index both without copying the input's points.
struct ClipVertices {
  const std::vector<K::Point_3>& base;
  const std::vector<VertexPlanes>& base_planes;  ///< empty if unknown
  std::vector<K::Point_3> cuts;
  std::vector<VertexPlanes> cut_planes;
  std::size_t size() const { return base.size() + cuts.size(); }
  const K::Point_3& point(std::size_t i) const { return i < base.size() ? base[i] : cuts[i - base.size()]; }
  const VertexPlanes& planes(std::size_t i) const {
    return i < base.size() ? base_planes[i] : cut_planes[i - base.size()];
  }
};

/// Per-thread scratch index arrays (reused across clips: no allocation once grown).
std::vector<int>& scratch(int which, std::size_t n) {
  thread_local std::vector<int> buf[4];
  std::vector<int>& v = buf[which];
  v.assign(n, -1);
  return v;
}

// Builds the part of the clipped polyhedron made of `faces` (loops over the clip's vertex
// ids) plus a cap on `cap_plane` closing the directed edges that lie on the cut plane.
ConvexPolyhedron assemble(const ClipVertices& all, std::vector<PolyFace>&& faces,
                          const std::vector<char>& on_plane, OrientedPlane cap_plane) {
  // Cap: the reversed on-plane edges of the part's loops form one cycle.
  const std::size_t nall = all.size();
  std::vector<int>& next = scratch(2, nall);
  std::size_t n_next = 0;
  int start = -1;
  for (const auto& f : faces) {
    const std::size_t n = f.loop.size();
    for (std::size_t k = 0; k < n; ++k) {
      const int a = f.loop[k], b = f.loop[(k + 1) % n];
      if (on_plane[a] && on_plane[b]) {
        XSECT_CHECK(next[std::size_t(b)] < 0, "cap vertex with two successors");
        next[std::size_t(b)] = a;
        ++n_next;
        start = b;
      }
    }
  }
  XSECT_CHECK(n_next >= 3, "clip cap with fewer than 3 edges");
  PolyFace cap{cap_plane, {}};
  cap.loop.reserve(n_next);
  int v = start;
  do {
    cap.loop.push_back(v);
    v = next[std::size_t(v)];
    XSECT_CHECK(v >= 0, "open clip cap");
    XSECT_CHECK(cap.loop.size() <= n_next, "clip cap is not one cycle");
  } while (v != start);
  XSECT_CHECK(cap.loop.size() == n_next, "clip cap is not one cycle");
  faces.push_back(std::move(cap));

  // Compact the vertices.
  ConvexPolyhedron out;
  const bool implicit = !all.base_planes.empty();
  out.vertices.reserve(nall);
  if (implicit) out.vplanes.reserve(nall);
  std::vector<int>& remap = scratch(3, nall);
  for (auto& f : faces)
    for (int& i : f.loop) {
      int& r = remap[std::size_t(i)];
      if (r < 0) {
        r = static_cast<int>(out.vertices.size());
        out.vertices.push_back(all.point(std::size_t(i)));
        if (implicit) out.vplanes.push_back(all.planes(std::size_t(i)));
      }
      i = r;
    }
  out.faces = std::move(faces);
  out.update_bbox();
  return out;
}

}  // namespace

ClipResult clip(const ConvexPolyhedron& p, OrientedPlane h, const PlaneTable& t, bool with_outside) {
  ClipResult r;
  // A face of p on h's plane decides without any predicate (and without forcing exact
  // evaluation of the vertices on it, which a side test of a point on the plane would).
  if (const int f = face_side(p, h); f != 0) {
    if (f < 0 || with_outside) (f < 0 ? r.inside : r.outside) = p;
    return r;
  }
  const std::size_t nv = p.vertices.size();
  const bool implicit = p.vplanes.size() == nv;
  thread_local std::vector<signed char> s;  // per-thread scratch (a clip runs per candidate)
  const auto [neg, pos] = vertex_sides(p.vertices, p.vplanes, h, t, s);
  if (!pos) {
    r.inside = p;
    return r;
  }
  if (!neg) {
    if (with_outside) r.outside = p;
    return r;
  }

  // Directed edge -> face, to find the second plane through a crossing edge (dense
  // nv x nv table, reused per thread: the cells have tens of vertices, so filling it is
  // cheaper than the node allocations of a hash map).
  std::vector<int>& edge_face = scratch(0, nv * nv);
  for (std::size_t fi = 0; fi < p.faces.size(); ++fi) {
    const auto& l = p.faces[fi].loop;
    for (std::size_t k = 0; k < l.size(); ++k)
      edge_face[std::size_t(l[k]) * nv + std::size_t(l[(k + 1) % l.size()])] = static_cast<int>(fi);
  }
  static const std::vector<VertexPlanes> kUnknown;
  ClipVertices all{p.vertices, implicit ? p.vplanes : kUnknown, {}, {}};
  std::vector<char> on_plane(nv);
  on_plane.reserve(2 * nv);  // the cut points follow (at most one per edge)
  for (std::size_t i = 0; i < nv; ++i) on_plane[i] = s[i] == 0;
  std::vector<int>& cut_cache = scratch(1, nv * nv);  // undirected edge -> cut vertex id
  auto cut = [&](int a, int b, int face) -> int {
    int& cached = cut_cache[std::size_t(std::min(a, b)) * nv + std::size_t(std::max(a, b))];
    if (cached >= 0) return cached;
    const int g = edge_face[std::size_t(b) * nv + std::size_t(a)];
    XSECT_CHECK(g >= 0, "polyhedron edge without a twin");
    const int f1 = p.faces[face].plane.id, f2 = p.faces[std::size_t(g)].plane.id;
    const int id = static_cast<int>(all.size());
    // The face planes of a crossing edge and the cut plane (which separates the edge's
    // end points strictly) meet in exactly one point.
    all.cuts.push_back(three_plane_point({f1, f2, h.id}, t));
    if (implicit) all.cut_planes.push_back({f1, f2, h.id});
    on_plane.push_back(1);
    cached = id;
    return id;
  };

  std::vector<PolyFace> in_faces, out_faces;
  in_faces.reserve(p.faces.size() + 1);  // + the cap (assemble)
  out_faces.reserve(p.faces.size() + 1);
  for (std::size_t fi = 0; fi < p.faces.size(); ++fi) {
    const PolyFace& f = p.faces[fi];
    bool fneg = false, fpos = false;
    for (int v : f.loop) {
      fneg |= s[v] < 0;
      fpos |= s[v] > 0;
    }
    XSECT_CHECK(fneg || fpos, "face on the cut plane of a split polyhedron");
    if (!fpos) {
      in_faces.push_back(f);
      continue;
    }
    if (!fneg) {
      if (with_outside) out_faces.push_back(f);
      continue;
    }
    PolyFace fin{f.plane, {}}, fout{f.plane, {}};
    const std::size_t n = f.loop.size();
    fin.loop.reserve(n + 1);
    fout.loop.reserve(n + 1);
    for (std::size_t k = 0; k < n; ++k) {
      const int a = f.loop[k], b = f.loop[(k + 1) % n];
      if (s[a] <= 0) fin.loop.push_back(a);
      if (s[a] >= 0 && with_outside) fout.loop.push_back(a);
      if (s[a] * s[b] < 0) {
        const int c = cut(a, b, static_cast<int>(fi));
        fin.loop.push_back(c);
        if (with_outside) fout.loop.push_back(c);
      }
    }
    in_faces.push_back(std::move(fin));
    if (with_outside) out_faces.push_back(std::move(fout));
  }
  r.inside = assemble(all, std::move(in_faces), on_plane, h);
  if (with_outside) r.outside = assemble(all, std::move(out_faces), on_plane, {h.id, !h.flip});
  return r;
}

FT volume(const ConvexPolyhedron& p) {
  // Sum of signed tetrahedra from vertex 0 over a fan of every face.
  FT v = 0;
  const K::Point_3& o = p.vertices[0];
  for (const auto& f : p.faces)
    for (std::size_t k = 1; k + 1 < f.loop.size(); ++k)
      v += CGAL::volume(o, p.vertices[f.loop[0]], p.vertices[f.loop[k]], p.vertices[f.loop[k + 1]]);
  return v;
}

bool is_valid(const ConvexPolyhedron& p, const PlaneTable& t) {
  std::unordered_map<std::uint64_t, int> edges;
  for (const auto& f : p.faces) {
    const K::Plane_3& pl = t.oriented(f.plane);
    if (f.loop.size() < 3) return false;
    for (std::size_t k = 0; k < f.loop.size(); ++k) {
      const int a = f.loop[k], b = f.loop[(k + 1) % f.loop.size()];
      if (!edges.emplace(edge_key(a, b), 1).second) return false;
      if (!pl.has_on(p.vertices[a])) return false;
    }
    for (const auto& v : p.vertices)
      if (pl.oriented_side(v) == CGAL::ON_POSITIVE_SIDE) return false;
  }
  for (const auto& [e, n] : edges)
    if (!edges.count(edge_key(static_cast<int>(e & 0xffffffffu), static_cast<int>(e >> 32))))
      return false;
  return CGAL::is_positive(volume(p));
}

}  // namespace xsect::core::internal
