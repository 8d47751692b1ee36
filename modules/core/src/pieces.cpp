// build_pieces: box faces and the affine front pieces of every section (DESIGN §2, §3.1).
// In-plane coordinates of a world point y for section Q (exact linear forms):
//   s(y) = u·(y-o), t(y) = v·(y-o), h(y) = n·(y-o)
// u, v are the input doubles taken as exact; n = u x v is normalised once in double and then
// taken as exact (DESIGN §3 "Exactness rules"). Input polygon vertices (x, y) are the points
// with s = x, t = y on h = 0. A 2D halfplane { a s + b t + c <= 0 } is the 3D halfspace
// { (a u + b v)·y + c - (a u + b v)·o <= 0 }: the prism over it along ker(s, t).
#include <CGAL/Interval_nt.h>
#include <CGAL/convex_hull_2.h>
#include <CGAL/Polygon_2_algorithms.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <cmath>
#include <exception>
#include <iterator>
#include <deque>
#include <limits>
#include <optional>
#include <unordered_map>

#include "internal/diagram_parallel.h"
#include "internal/pieces.h"
#include "internal/pieces_2d.h"
#include "xsect/common/errors.h"

namespace xsect::core::internal {
namespace {

// Protected intervals: every operation sets the rounding mode itself, so prism_bbox and the
// a/w range below are rigorous with no Protect_FPU_rounding scope around them. The
// unprotected Interval_nt<false> is rigorous only inside such a scope (rounding towards +inf);
// under the default round-to-nearest its sums and products can exclude the exact value.
// Measured: no difference on the pieces stage (a few thousand interval operations per run).
using IA = CGAL::Interval_nt<true>;
using P3 = K::Point_3;
using V3 = K::Vector_3;

struct Frame {
  P3 o;
  V3 u, v, n;
  std::array<std::array<IA, 3>, 3> inv;  ///< rows: y - o = inv · (s, t, h), rigorous intervals
};

Frame make_frame(const sections::Section& sec) {
  Frame f;
  f.o = P3(sec.origin.x, sec.origin.y, sec.origin.z);
  f.u = V3(sec.u.x, sec.u.y, sec.u.z);
  f.v = V3(sec.v.x, sec.v.y, sec.v.z);
  XSECT_CHECK(norm(sec.normal()) > 0, "section axes are parallel (validation missed it)");
  const Vector3 nd = sec.unit_normal();  // the same doubles validate_sections' same-plane rule uses
  f.n = V3(nd.x, nd.y, nd.z);
  // Exact inverse of M (rows u, v, n), then rigorous intervals of its entries.
  const std::array<V3, 3> r{f.u, f.v, f.n};
  const FT det = CGAL::determinant(r[0], r[1], r[2]);
  XSECT_CHECK(!CGAL::is_zero(det), "singular section frame");
  // inv = adj(M)/det; columns of inv are (r1 x r2, r2 x r0, r0 x r1)/det.
  const std::array<V3, 3> c{CGAL::cross_product(r[1], r[2]), CGAL::cross_product(r[2], r[0]),
                            CGAL::cross_product(r[0], r[1])};
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) f.inv[std::size_t(i)][std::size_t(j)] = CGAL::to_interval(c[std::size_t(j)][i] / det);
  return f;
}

/// L(y) = g·y + k for the in-plane affine form a s + b t + c. Computed on exact values and
/// kept exact: the pieces' bounds and times are lazy *leaves* (like prism_plane below). As
/// lazy expressions, the diagram's first exact use of each (interning a bound, a time
/// difference) walked the whole expression node by node, each node under CGAL's call_once
/// (a futex system call): fan phantom, 838 pieces, ~15% of the diagram stage.
struct Affine3 {
  EK::Vector_3 g;
  EK::FT k;
};
Affine3 lift(const Frame& f, const Affine2& a) {
  const EK::Vector_3 g = CGAL::exact(a.a) * CGAL::exact(f.u) + CGAL::exact(a.b) * CGAL::exact(f.v);
  return {g, CGAL::exact(a.c) - g * (CGAL::exact(f.o) - CGAL::ORIGIN)};
}
K::Plane_3 plane_le0(const Affine3& L) {
  return K::Plane_3::Rep(EK::Plane_3(L.g.x(), L.g.y(), L.g.z(), L.k));
}
Affine3 neg(const Affine3& L) { return {-L.g, -L.k}; }
Affine3 sub(const Affine3& A, const Affine3& B) { return {A.g - B.g, A.k - B.k}; }
Affine3 add(const Affine3& A, const Affine3& B) { return {A.g + B.g, A.k + B.k}; }

/// Prism planes in integers. Bounds and image prism planes are used only as halfspaces
/// (the plane table interns them as primitive integer vectors: PlaneTable::intern), so any
/// positive multiple is the same plane. Computed as one in integer arithmetic from
/// homogeneous points: as rationals (dy u - dx v, c - g·o) each of ~20 operations
/// normalised its result by gcds (fan phantom: prism planes ~1/3 of the pieces stage).
/// The frame: u = U/du, v = V/du, o = O/dO (the doubles, exact; du, dO powers of two).
struct IntFrame {
  std::array<mpz_class, 3> U, V;
  mpz_class dO, uo, vo, dudo;  ///< dO, U·O, V·O, du·dO
};
IntFrame int_frame(const Frame& f) {
  const EK::Vector_3 &u = CGAL::exact(f.u), &v = CGAL::exact(f.v);
  const EK::Point_3& o = CGAL::exact(f.o);
  mpz_class du = 1, dO = 1;
  for (int i = 0; i < 3; ++i) {
    mpz_lcm(du.get_mpz_t(), du.get_mpz_t(), u[i].get_den_mpz_t());
    mpz_lcm(du.get_mpz_t(), du.get_mpz_t(), v[i].get_den_mpz_t());
    mpz_lcm(dO.get_mpz_t(), dO.get_mpz_t(), o[i].get_den_mpz_t());
  }
  IntFrame F;
  std::array<mpz_class, 3> O;
  for (int i = 0; i < 3; ++i) {
    F.U[std::size_t(i)] = u[i].get_num() * (du / u[i].get_den());
    F.V[std::size_t(i)] = v[i].get_num() * (du / v[i].get_den());
    O[std::size_t(i)] = o[i].get_num() * (dO / o[i].get_den());
  }
  F.dO = dO;
  F.uo = F.U[0] * O[0] + F.U[1] * O[1] + F.U[2] * O[2];
  F.vo = F.V[0] * O[0] + F.V[1] * O[1] + F.V[2] * O[2];
  F.dudo = du * dO;
  return F;
}
/// The prism over the halfplane left of p -> q (the right side excluded), { L <= 0 }, L a
/// positive multiple of lift(f, {dy, -dx, dx p_t - dy p_s}): the 2D line is -(p × q) of the
/// homogeneous points (scaled by w_p w_q > 0), lifted with the integer frame (scaled by
/// du dO > 0), then divided by the gcd of its coefficients.
EK::Plane_3 prism_plane(const IntFrame& F, const Hom2& p, const Hom2& q) {
  const mpz_class a = p.w * q.y - p.y * q.w, b = p.x * q.w - p.w * q.x, c = p.y * q.x - p.x * q.y;
  std::array<mpz_class, 4> L;
  for (std::size_t i = 0; i < 3; ++i) L[i] = F.dO * (a * F.U[i] + b * F.V[i]);
  L[3] = c * F.dudo - a * F.uo - b * F.vo;
  mpz_class g = 0;
  for (const auto& x : L) mpz_gcd(g.get_mpz_t(), g.get_mpz_t(), x.get_mpz_t());
  XSECT_CHECK(g != 0, "degenerate prism edge");
  for (auto& x : L) mpz_divexact(x.get_mpz_t(), x.get_mpz_t(), g.get_mpz_t());
  return EK::Plane_3(mpq_class(L[0]), mpq_class(L[1]), mpq_class(L[2]), mpq_class(L[3]));
}

/// The prism planes of one section, each computed once per undirected edge: adjacent
/// polygons (image parts, strips, exterior faces, known parts) share most edges (fan
/// phantom: 4,809 polygon edges, 1,495 distinct), and the two directions of an edge give
/// exactly opposite planes. Each direction is one lazy leaf, shared by every polygon with
/// that edge (so it is also evaluated once downstream).
class PrismPlanes {
 public:
  explicit PrismPlanes(const Frame& f) : F_(int_frame(f)) {}

  std::vector<K::Plane_3> of(const Ring2E& ring) {
    const std::size_t m = ring.size();
    std::vector<K::Plane_3> out;
    out.reserve(m);
    for (std::size_t i = 0; i < m; ++i) out.push_back(side(ring[i], ring[(i + 1) % m]));
    return out;
  }

 private:
  static constexpr std::size_t kNone = ~std::size_t(0);
  struct Entry {
    Point2E lo, hi;        ///< lo < hi lexicographically (exact values known)
    EK::Plane_3 exact_up;  ///< the prism left of lo -> hi (that of hi -> lo is its opposite)
    std::optional<K::Plane_3> up, down;  ///< the lazy leaves, made when first asked for
    std::size_t next = kNone;            ///< next entry with the same key
  };
  struct KeyHash {
    std::size_t operator()(const std::array<double, 4>& k) const {
      std::size_t h = 0;
      for (double d : k) h = h * 1000003u ^ std::hash<double>()(d);
      return h;
    }
  };

  K::Plane_3 side(const Point2E& p, const Point2E& q) {
    const EK::Point_2 &P = CGAL::exact(p), &Q = CGAL::exact(q);
    const bool up = CGAL::compare_xy(P, Q) == CGAL::SMALLER;
    const Point2E &lo = up ? p : q, &hi = up ? q : p;
    const EK::Point_2 &L = up ? P : Q, &H = up ? Q : P;
    // Key: the (tight, as the exact values are known) intervals' lower ends; equality is
    // checked on the exact points.
    const std::array<double, 4> key{lo.approx().x().inf(), lo.approx().y().inf(), hi.approx().x().inf(),
                                    hi.approx().y().inf()};
    const auto [it, fresh] = index_.try_emplace(key, kNone);
    Entry* hit = nullptr;
    for (std::size_t e = it->second; e != kNone && !hit; e = entries_[e].next)
      if (CGAL::exact(entries_[e].lo) == L && CGAL::exact(entries_[e].hi) == H) hit = &entries_[e];
    if (!hit) {
      entries_.push_back({lo, hi, prism_plane(F_, homogeneous(L), homogeneous(H)), {}, {}, it->second});
      it->second = entries_.size() - 1;
      hit = &entries_.back();
    }
    if (up) {
      if (!hit->up) hit->up = K::Plane_3(K::Plane_3::Rep(hit->exact_up));
      return *hit->up;
    }
    if (!hit->down) hit->down = K::Plane_3(K::Plane_3::Rep(hit->exact_up.opposite()));
    return *hit->down;
  }

  IntFrame F_;
  std::deque<Entry> entries_;  // deque: `hit` stays valid while appending
  std::unordered_map<std::array<double, 4>, std::size_t, KeyHash> index_;  ///< key -> last entry
};

/// Box cross-section D of the plane h = 0 in (s, t), counter-clockwise; empty if the plane
/// meets the box in less than a polygon.
Ring2E box_cross_section(const Frame& f, const Box3& b) {
  std::array<std::array<FT, 3>, 8> c;  // (s, t, h) of the 8 corners
  for (int i = 0; i < 8; ++i) {
    const P3 y(i & 1 ? b.max.x : b.min.x, i & 2 ? b.max.y : b.min.y, i & 4 ? b.max.z : b.min.z);
    const V3 d = y - f.o;
    c[std::size_t(i)] = {d * f.u, d * f.v, d * f.n};
  }
  std::vector<Point2E> pts;
  for (int i = 0; i < 8; ++i) {
    const auto& ci = c[std::size_t(i)];
    if (CGAL::is_zero(ci[2])) pts.emplace_back(ci[0], ci[1]);
    for (int bit = 1; bit < 8; bit <<= 1) {
      if (i & bit) continue;
      const auto& cj = c[std::size_t(i | bit)];
      if (CGAL::sign(ci[2]) * CGAL::sign(cj[2]) != CGAL::NEGATIVE) continue;
      const FT lam = ci[2] / (ci[2] - cj[2]);
      pts.emplace_back(ci[0] + lam * (cj[0] - ci[0]), ci[1] + lam * (cj[1] - ci[1]));
    }
  }
  Ring2E hull;
  CGAL::convex_hull_2(pts.begin(), pts.end(), std::back_inserter(hull), K());
  return normalize_convex(hull);
}

struct Assembler {
  const Box3& box;
  std::vector<Piece>& out;

  CGAL::Bbox_3 prism_bbox(const Frame& f, const Ring2E& ring, IA hlo, IA hhi) const {
    double lo[3] = {box.max.x, box.max.y, box.max.z}, hi[3] = {box.min.x, box.min.y, box.min.z};
    const double o[3] = {CGAL::to_double(f.o.x()), CGAL::to_double(f.o.y()), CGAL::to_double(f.o.z())};
    for (const auto& p : ring) {
      const IA s(CGAL::to_interval(p.x())), t(CGAL::to_interval(p.y()));
      for (const IA& h : {hlo, hhi}) {
        for (int i = 0; i < 3; ++i) {
          const auto& r = f.inv[std::size_t(i)];
          const IA x = IA(o[i]) + r[0] * s + r[1] * t + r[2] * h;
          lo[i] = std::min(lo[i], x.inf());
          hi[i] = std::max(hi[i], x.sup());
        }
      }
    }
    const double bl[3] = {box.min.x, box.min.y, box.min.z}, bh[3] = {box.max.x, box.max.y, box.max.z};
    for (int i = 0; i < 3; ++i) {
      lo[i] = std::max(lo[i], bl[i]);
      hi[i] = std::min(hi[i], bh[i]);
    }
    return CGAL::Bbox_3(lo[0], lo[1], lo[2], hi[0], hi[1], hi[2]);
  }

  template <class Extra>
  void emit(int section, sections::Label label, const std::vector<K::Plane_3>& prism,
            const Extra& extra, const Affine3& tau, const CGAL::Bbox_3& bb) {
    Piece p;
    p.section = section;
    p.label = label;
    p.bounds.reserve(prism.size() + extra.size());
    p.bounds.insert(p.bounds.end(), prism.begin(), prism.end());
    for (const auto& L : extra) p.bounds.push_back(plane_le0(L));
    p.tau_grad = V3(V3::Rep(tau.g));  // lazy leaves holding the exact values
    p.tau_const = FT(tau.k);
    p.bbox = bb;
    out.push_back(std::move(p));
  }

  void add_section(int index, const sections::Section& sec, const ReconstructOptions& opt,
                   ExtendedImage& image) {
    const Frame f = make_frame(sec);
    const Ring2E D = box_cross_section(f, box);
    if (D.empty()) return;  // the plane misses the box: it constrains nothing inside
    KnownImage2 img = label_known_region(sec, D);
    // E_Q: labelled convex polygons (image on K, label strips outside K).
    std::vector<LabelledConvex2> labelled = std::move(img.inside);
    std::vector<LabelledConvex2> faces;  // affine-tau parts outside K
    bool convex_max = false;             // a = max(0, max of the faces' offsets) on D
    if (sec.known) {
      auto ext = extend_image(sec, img.boundaries, D, &faces, &convex_max);
      labelled.insert(labelled.end(), std::make_move_iterator(ext.begin()), std::make_move_iterator(ext.end()));
    }
    image.section = index;
    image.s_grad = f.u;
    image.s_const = -(f.u * (f.o - CGAL::ORIGIN));
    image.t_grad = f.v;
    image.t_const = -(f.v * (f.o - CGAL::ORIGIN));
    image.plane = K::Plane_3(f.n.x(), f.n.y(), f.n.z(), -(f.n * (f.o - CGAL::ORIGIN)));
    // The input vertices in 3D: the point y of the plane with s(y) = s, t(y) = t, solved
    // exactly (Cramer: rows u, v, n of the frame, nonsingular by make_frame).
    const V3 cvn = CGAL::cross_product(f.v, f.n), cnu = CGAL::cross_product(f.n, f.u),
             cuv = CGAL::cross_product(f.u, f.v);
    const FT det = f.u * cvn, bn = f.n * (f.o - CGAL::ORIGIN);
    auto add_ring = [&](const Ring2& r) {
      for (const Point2& q : r) {
        const FT bs = FT(q.x) - image.s_const, bt = FT(q.y) - image.t_const;
        image.contour_vertices.push_back(CGAL::ORIGIN + (bs * cvn + bt * cnu + bn * cuv) / det);
      }
      image.contour_ring_ends.push_back(image.contour_vertices.size());
    };
    for (const auto& reg : sec.regions) {
      add_ring(reg.shape.outer);
      for (const auto& h : reg.shape.holes) add_ring(h);
    }
    PrismPlanes planes(f);
    auto prism_of = [&](const Ring2E& ring) { return planes.of(ring); };
    image.polygons.reserve(labelled.size());
    for (auto& part : labelled) {
      ImagePolygon ip;
      ip.label = part.label;
      ip.prism = prism_of(part.ring);
      for (int k = 0; k < 2; ++k) ip.lo[k] = HUGE_VAL, ip.hi[k] = -HUGE_VAL;
      for (const auto& p : part.ring) {
        const auto sx = CGAL::to_interval(p.x()), sy = CGAL::to_interval(p.y());
        ip.lo[0] = std::min(ip.lo[0], sx.first);
        ip.hi[0] = std::max(ip.hi[0], sx.second);
        ip.lo[1] = std::min(ip.lo[1], sy.first);
        ip.hi[1] = std::max(ip.hi[1], sy.second);
      }
      ip.ring = std::move(part.ring);
      image.polygons.push_back(std::move(ip));
    }
    image.build_index();

    // h range over the box, rigorous.
    IA hlo(0), hhi(0);
    {
      bool first = true;
      for (int i = 0; i < 8; ++i) {
        const P3 y(i & 1 ? box.max.x : box.min.x, i & 2 ? box.max.y : box.min.y,
                   i & 4 ? box.max.z : box.min.z);
        const IA h(CGAL::to_interval((y - f.o) * f.n));
        if (first) hlo = IA(h.inf()), hhi = IA(h.sup());
        hlo = IA(std::min(hlo.inf(), h.inf()));
        hhi = IA(std::max(hhi.sup(), h.sup()));
        first = false;
      }
    }
    const EK::Vector_3& en = CGAL::exact(f.n);
    const Affine3 H{en, -(en * (CGAL::exact(f.o) - CGAL::ORIGIN))};  // h(y)
    const FT w(opt.extension_speed);
    auto emit_known = [&](const Ring2E& ring) {
      const auto prism = prism_of(ring);
      emit(index, 0, prism, std::array<Affine3, 1>{neg(H)}, H, prism_bbox(f, ring, IA(0), hhi));
      emit(index, 0, prism, std::array<Affine3, 1>{H}, neg(H), prism_bbox(f, ring, hlo, IA(0)));
    };
    // a/w on a face of the exterior (affine there), and a rigorous upper bound of it.
    struct FaceTime {
      Affine3 A;
      IA sup;
    };
    auto face_time = [&](const LabelledConvex2& part) {
      const Affine2& a = *part.offset;
      double amax = 0;
      for (const auto& p : part.ring) amax = std::max(amax, IA(CGAL::to_interval(a(p))).sup());
      Affine3 A = lift(f, a);
      const EK::FT& ew = CGAL::exact(w);
      A.g = A.g / ew;
      A.k = A.k / ew;
      return FaceTime{A, IA(amax) / IA(opt.extension_speed)};
    };
    // The wedge piece of one exterior face: { |h| <= a/w }, tau = a/w.
    auto emit_wedge = [&](const LabelledConvex2& part, const std::vector<K::Plane_3>& prism,
                          const FaceTime& t) {
      emit(index, 0, prism, std::array<Affine3, 2>{sub(H, t.A), sub(neg(H), t.A)}, t.A,
           prism_bbox(f, part.ring, IA(-t.sup.sup()), IA(t.sup.sup())));
    };
    if (convex_max) {
      // Convex K: tau = max(h, -h, a_e/w over the exterior faces e) on the prism over D, a
      // maximum of m + 2 affine functions (DESIGN.md §3: m + 2 pieces for m edges). The
      // region where h is the maximum, { h >= 0, h >= a_e/w for all e }, is ONE convex
      // piece over K and every face (so is the one of -h); only the wedges { |h| <= a_e/w }
      // remain per face. The per-face pieces (3 per face, 2 over K) had the same tau = h
      // on each of their upper parts, but as different owners they cut the diagram along
      // every face boundary for nothing (fan phantom: 1,348 pieces, 30k cells).
      std::vector<FaceTime> times;
      std::vector<Affine3> up{neg(H)}, down{H};
      for (const auto& part : faces) {
        times.push_back(face_time(part));
        up.push_back(sub(times.back().A, H));    // a_e/w - h <= 0
        down.push_back(add(times.back().A, H));  // a_e/w + h <= 0
      }
      const auto prism = prism_of(D);
      emit(index, 0, prism, up, H, prism_bbox(f, D, IA(0), hhi));
      emit(index, 0, prism, down, neg(H), prism_bbox(f, D, hlo, IA(0)));
      for (std::size_t i = 0; i < faces.size(); ++i) emit_wedge(faces[i], prism_of(faces[i].ring), times[i]);
      return;
    }
    if (!sec.known) {
      emit_known(D);  // a full section: two pieces over all of D
      return;
    }
    // Two pieces per convex part of K ∩ D (K's own parts: label_known_region).
    for (const auto& ring : img.known_parts) emit_known(ring);
    for (const auto& part : faces) {
      const FaceTime t = face_time(part);
      const auto prism = prism_of(part.ring);
      emit(index, 0, prism, std::array<Affine3, 1>{sub(t.A, H)}, H, prism_bbox(f, part.ring, IA(0), hhi));
      emit(index, 0, prism, std::array<Affine3, 1>{add(t.A, H)}, neg(H), prism_bbox(f, part.ring, hlo, IA(0)));
      emit_wedge(part, prism, t);
    }
  }
};

}  // namespace

void ExtendedImage::build_index() {
  bins.clear();
  gn[0] = gn[1] = 0;
  if (polygons.empty()) return;
  double lo[2] = {HUGE_VAL, HUGE_VAL}, hi[2] = {-HUGE_VAL, -HUGE_VAL};
  for (const auto& p : polygons)
    for (int k = 0; k < 2; ++k) lo[k] = std::min(lo[k], p.lo[k]), hi[k] = std::max(hi[k], p.hi[k]);
  const int n = std::clamp(static_cast<int>(std::sqrt(double(polygons.size()))), 1, 256);
  for (int k = 0; k < 2; ++k) {
    glo[k] = lo[k];
    gn[k] = n;
    gcell[k] = std::max((hi[k] - lo[k]) / n, std::numeric_limits<double>::min());
  }
  bins.assign(std::size_t(n) * std::size_t(n), {});
  for (std::size_t i = 0; i < polygons.size(); ++i) {
    int a[2], b[2];
    for (int k = 0; k < 2; ++k) {
      a[k] = std::clamp(static_cast<int>(std::floor((polygons[i].lo[k] - glo[k]) / gcell[k])), 0, n - 1);
      b[k] = std::clamp(static_cast<int>(std::floor((polygons[i].hi[k] - glo[k]) / gcell[k])), 0, n - 1);
    }
    for (int y = a[1]; y <= b[1]; ++y)
      for (int x = a[0]; x <= b[0]; ++x) bins[std::size_t(y) * std::size_t(n) + std::size_t(x)].push_back(int(i));
  }
}

std::vector<int> ExtendedImage::candidates(const double lo[2], const double hi[2]) const {
  std::vector<int> out;
  if (bins.empty()) return out;
  int a[2], b[2];
  for (int k = 0; k < 2; ++k) {
    a[k] = std::clamp(static_cast<int>(std::floor((lo[k] - glo[k]) / gcell[k])), 0, gn[k] - 1);
    b[k] = std::clamp(static_cast<int>(std::floor((hi[k] - glo[k]) / gcell[k])), 0, gn[k] - 1);
  }
  for (int y = a[1]; y <= b[1]; ++y)
    for (int x = a[0]; x <= b[0]; ++x)
      for (int i : bins[std::size_t(y) * std::size_t(gn[0]) + std::size_t(x)]) {
        const ImagePolygon& p = polygons[std::size_t(i)];
        if (p.lo[0] <= hi[0] && lo[0] <= p.hi[0] && p.lo[1] <= hi[1] && lo[1] <= p.hi[1]) out.push_back(i);
      }
  std::sort(out.begin(), out.end());
  out.erase(std::unique(out.begin(), out.end()), out.end());
  return out;
}

std::int32_t ExtendedImage::label_at(const K::Point_3& y) const {
  const FT s = s_grad * (y - CGAL::ORIGIN) + s_const, t = t_grad * (y - CGAL::ORIGIN) + t_const;
  const K::Point_2 p(s, t);
  for (const auto& poly : polygons) {
    bool in = true;
    for (std::size_t i = 0, m = poly.ring.size(); i < m && in; ++i)
      in = CGAL::orientation(poly.ring[i], poly.ring[(i + 1) % m], p) != CGAL::RIGHT_TURN;
    if (in) return poly.label;
  }
  return -1;
}

FrontPieces build_pieces(const sections::SectionSet& s, const ResolvedBox& rb,
                         const ReconstructOptions& opt) {
  if (!(opt.extension_speed > 0) || !std::isfinite(opt.extension_speed))
    throw InputError("", std::nullopt, "extension_speed",
                     "must be a finite number > 0 (got " + std::to_string(opt.extension_speed) + ")",
                     "pass --extension-speed W with W > 0 (1 = the paper)");
  const Box3& b = rb.box;
  std::vector<Piece> out;
  const CGAL::Bbox_3 bb(b.min.x, b.min.y, b.min.z, b.max.x, b.max.y, b.max.z);
  const double lo[3] = {b.min.x, b.min.y, b.min.z}, hi[3] = {b.max.x, b.max.y, b.max.z};
  for (int axis = 0; axis < 3; ++axis) {
    for (int side = 0; side < 2; ++side) {
      Piece p;
      p.section = -(2 * axis + side + 1);
      p.label = 0;
      FT g[3] = {0, 0, 0};
      g[axis] = side == 0 ? 1 : -1;
      p.tau_grad = V3(g[0], g[1], g[2]);
      p.tau_const = side == 0 ? FT(-lo[axis]) : FT(hi[axis]);
      p.bbox = bb;
      out.push_back(std::move(p));
    }
  }
  FrontPieces fp;
  const std::size_t n = s.sections.size();
  fp.images.resize(n);
  // Sections are independent: each builds its own pieces and image from its own exact
  // objects (no lazy object is shared between two sections, CGAL's skeleton and
  // triangulations are per call), so they run on the pool and are concatenated in section
  // order: the same pieces, in the same order, for any --threads. The heaviest sections
  // (most vertices) are started first so that the last one to finish is a light one.
  std::vector<std::vector<Piece>> per(n);
  std::vector<std::exception_ptr> error(n);
  std::vector<std::size_t> order(n);
  for (std::size_t i = 0; i < n; ++i) order[i] = i;
  std::vector<std::size_t> cost(n);
  for (std::size_t i = 0; i < n; ++i) cost[i] = sections::count_vertices(s.sections[i]);
  std::stable_sort(order.begin(), order.end(),
                   [&](std::size_t x, std::size_t y) { return cost[x] > cost[y]; });
  std::atomic<std::size_t> next{0};
  auto work = [&] {
    for (std::size_t k; (k = next.fetch_add(1)) < n;) {
      const std::size_t i = order[k];
      try {
        Assembler as{b, per[i]};
        as.add_section(int(i), s.sections[i], opt, fp.images[i]);
      } catch (...) {
        error[i] = std::current_exception();
      }
    }
  };
  // parallel_for runs fewer than 8 indices serially; sections are heavy enough to share
  // from 2 on (fan phantom, 4 frames: ~25 ms each).
  const std::size_t threads = std::min<std::size_t>(std::size_t(std::max(opt.threads, 1)), n);
  run_on_pool(threads > 1 ? threads - 1 : 0, [](void* w) { (*static_cast<decltype(work)*>(w))(); }, &work);
  for (const auto& e : error)  // the first failing section in input order, whatever the threads
    if (e) std::rethrow_exception(e);
  for (auto& v : per) std::move(v.begin(), v.end(), std::back_inserter(out));
  fp.pieces = std::move(out);
  return fp;
}

}  // namespace xsect::core::internal
