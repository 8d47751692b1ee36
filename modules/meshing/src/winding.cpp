// xsect::meshing exact winding numbers along rays (winding.h). The fairing's nesting guard
// counts its own rays (Epick, from vertices, which need no construction); here the start
// is a triangle's centroid, a construction, so the kernel is Epeck.
#include "xsect/meshing/winding.h"

#include <CGAL/Exact_predicates_exact_constructions_kernel.h>
#include <CGAL/box_intersection_d.h>

#include <algorithm>
#include <array>
#include <cmath>

#include "xsect/meshing/triangle_components.h"

namespace xsect::meshing {

namespace {

using K = CGAL::Epeck;

double coord(const Point3& p, int i) { return i == 0 ? p.x : i == 1 ? p.y : p.z; }

struct Ray {
  K::Point_3 q;      // exact start
  K::Point_2 q2;     // q in the (u, v) plane across the ray
  int axis = 0;      // k: the ray runs along +-e_k; u = k + 1, v = k + 2 (mod 3)
  int dir = 0;       // +1 or -1
  std::int32_t skip = -1;
};

/// Sign of the orientation of (q', p, r) in the (u, v) plane, q' = q + (e, e^2) for an
/// infinitesimal e > 0: the sign of the constant term, else of the coefficient of e
/// (p.v - r.v), else of e^2 (r.u - p.u); 0 only when p and r coincide in (u, v).
int perturbed_orientation(const Ray& ray, const Point3& p, const Point3& r) {
  const int u = (ray.axis + 1) % 3, v = (ray.axis + 2) % 3;
  const CGAL::Orientation o =
      CGAL::orientation(ray.q2, K::Point_2(coord(p, u), coord(p, v)), K::Point_2(coord(r, u), coord(r, v)));
  if (o != CGAL::COLLINEAR) return o == CGAL::LEFT_TURN ? 1 : -1;
  if (coord(p, v) != coord(r, v)) return coord(p, v) > coord(r, v) ? 1 : -1;
  if (coord(r, u) != coord(p, u)) return coord(r, u) > coord(p, u) ? 1 : -1;
  return 0;
}

}  // namespace

std::vector<std::int64_t> winding_in_front(const std::vector<Point3>& v, const std::vector<Tri>& tris,
                                           const std::vector<WindingQuery>& queries) {
  std::vector<std::int64_t> w(queries.size(), 0);
  using Box = CGAL::Box_intersection_d::Box_with_info_d<double, 3, std::int32_t>;
  std::vector<Box> tri_boxes;
  tri_boxes.reserve(tris.size());
  std::array<double, 3> lo_all{HUGE_VAL, HUGE_VAL, HUGE_VAL}, hi_all{-HUGE_VAL, -HUGE_VAL, -HUGE_VAL};
  for (std::size_t t = 0; t < tris.size(); ++t) {
    double lo[3], hi[3];
    for (int i = 0; i < 3; ++i) {
      lo[i] = std::min({coord(v[tris[t][0]], i), coord(v[tris[t][1]], i), coord(v[tris[t][2]], i)});
      hi[i] = std::max({coord(v[tris[t][0]], i), coord(v[tris[t][1]], i), coord(v[tris[t][2]], i)});
      lo_all[i] = std::min(lo_all[i], lo[i]);
      hi_all[i] = std::max(hi_all[i], hi[i]);
    }
    tri_boxes.emplace_back(lo, hi, static_cast<std::int32_t>(t));
  }
  std::vector<Ray> rays(queries.size());
  std::vector<Box> ray_boxes;
  ray_boxes.reserve(queries.size());
  for (std::size_t i = 0; i < queries.size(); ++i) {
    const WindingQuery& qu = queries[i];
    const K::Point_3 a(qu.a.x, qu.a.y, qu.a.z), b(qu.b.x, qu.b.y, qu.b.z), c(qu.c.x, qu.c.y, qu.c.z);
    const K::Vector_3 n = CGAL::cross_product(b - a, c - a);
    // The axis of the largest normal component (approximately largest; its sign is exact).
    int k = 0;
    for (int j = 1; j < 3; ++j)
      if (std::abs(CGAL::to_double(n[j])) > std::abs(CGAL::to_double(n[k]))) k = j;
    const CGAL::Sign s = CGAL::sign(n[k]);
    if (s == CGAL::ZERO) {  // the largest component is 0 only for a degenerate triangle
      w[i] = kWindingUndecided;
      continue;
    }
    Ray& r = rays[i];
    r.q = CGAL::centroid(a, b, c);
    r.axis = k;
    r.dir = s == CGAL::POSITIVE ? 1 : -1;
    r.skip = qu.skip;
    r.q2 = K::Point_2(r.q[(k + 1) % 3], r.q[(k + 2) % 3]);
    if (tris.empty()) continue;
    const CGAL::Bbox_3 qb = r.q.bbox();
    double lo[3] = {qb.xmin(), qb.ymin(), qb.zmin()}, hi[3] = {qb.xmax(), qb.ymax(), qb.zmax()};
    if (r.dir > 0) hi[k] = std::max(hi[k], hi_all[k]);
    else lo[k] = std::min(lo[k], lo_all[k]);
    ray_boxes.emplace_back(lo, hi, static_cast<std::int32_t>(i));
  }
  CGAL::box_intersection_d(ray_boxes.begin(), ray_boxes.end(), tri_boxes.begin(), tri_boxes.end(),
                           [&](const Box& rb, const Box& tb) {
                             const std::int32_t i = rb.info(), t = tb.info();
                             const Ray& r = rays[i];
                             if (t == r.skip || w[i] == kWindingUndecided) return;
                             const Point3 &a = v[tris[t][0]], &b = v[tris[t][1]], &c = v[tris[t][2]];
                             // q' projects inside the triangle; s0 = sign of its normal's k component.
                             const int s0 = perturbed_orientation(r, a, b);
                             if (s0 == 0 || perturbed_orientation(r, b, c) != s0 ||
                                 perturbed_orientation(r, c, a) != s0)
                               return;
                             // q + lambda dir e_k meets the plane at lambda > 0 iff (q - a).n has sign -dir s0.
                             const CGAL::Orientation o3 = CGAL::orientation(
                                 K::Point_3(a.x, a.y, a.z), K::Point_3(b.x, b.y, b.z), K::Point_3(c.x, c.y, c.z), r.q);
                             if (o3 == CGAL::COPLANAR) {  // q on the triangle
                               w[i] = kWindingUndecided;
                               return;
                             }
                             if ((o3 == CGAL::POSITIVE ? 1 : -1) == -r.dir * s0) w[i] += r.dir * s0;  // +1 leaving
                           });
  return w;
}

std::vector<WindingViolation> winding_violations(const InterfaceMesh& m, const std::vector<Label>& labels) {
  std::vector<WindingViolation> out;
  const TriangleComponents sheets =
      triangle_components(m.triangles, [](const EdgeTriangles& e) { return e.size() == 2; });
  std::vector<std::size_t> sample(sheets.count, m.triangles.size());
  for (std::size_t t = m.triangles.size(); t-- > 0;) sample[std::size_t(sheets.of[t])] = t;
  for (Label l : labels) {
    const LabelSurface s = extract_label_surface(m, l);
    std::vector<std::int32_t> local(m.triangles.size(), -1);  // index in s (same order)
    for (std::size_t t = 0, k = 0; t < m.triangles.size(); ++t)
      if ((m.label_back[t] == l) != (m.label_front[t] == l)) local[t] = static_cast<std::int32_t>(k++);
    Point3 lo = s.vertices.empty() ? Point3{} : s.vertices[0], hi = lo;
    for (const Point3& p : s.vertices) {
      lo = {std::min(lo.x, p.x), std::min(lo.y, p.y), std::min(lo.z, p.z)};
      hi = {std::max(hi.x, p.x), std::max(hi.y, p.y), std::max(hi.z, p.z)};
    }
    auto apart = [&](const Tri& tri) {
      const Point3 &a = m.vertices[tri[0]], &b = m.vertices[tri[1]], &c = m.vertices[tri[2]];
      return std::max({a.x, b.x, c.x}) < lo.x || std::min({a.x, b.x, c.x}) > hi.x ||
             std::max({a.y, b.y, c.y}) < lo.y || std::min({a.y, b.y, c.y}) > hi.y ||
             std::max({a.z, b.z, c.z}) < lo.z || std::min({a.z, b.z, c.z}) > hi.z;
    };
    std::vector<WindingQuery> q;
    std::vector<std::size_t> asked;  // the sample triangle per query
    for (std::size_t t : sample) {
      const Tri& tri = m.triangles[t];
      if (local[t] < 0 && apart(tri)) continue;
      q.push_back({m.vertices[tri[0]], m.vertices[tri[1]], m.vertices[tri[2]], local[t]});
      asked.push_back(t);
    }
    const std::vector<std::int64_t> w = winding_in_front(s.vertices, s.triangles, q);
    for (std::size_t k = 0; k < asked.size(); ++k) {
      const std::int64_t expected = m.label_front[asked[k]] == l ? 1 : 0;
      if (w[k] != expected) out.push_back({asked[k], l, w[k], expected});
    }
  }
  return out;
}

}  // namespace xsect::meshing
