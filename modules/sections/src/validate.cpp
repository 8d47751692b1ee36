// validate_sections: exact (CGAL Epeck) checks and the few repairs we allow.
// What is repaired and what is refused: docs/sections.md.
//
// Polygon checks use one tool, a *coverage arrangement*: the edges of a set of oriented
// rings go into a CGAL Arrangement_2 (one sweep, O((n + k) log n) for n edges and k
// intersections), every edge carries the weight of the rings it comes from (interior on
// the left of its ring), and a breadth-first walk from the unbounded face (coverage 0)
// gives each face its coverage = the number of polygons covering it. A valid polygon with
// holes covers every face 0 or 1 times; valid regions cover at most once together; a
// region lies in the known region iff no face has region coverage above known coverage.
// Touching (shared vertices and shared edges) never changes coverage, so it is allowed.
#include <algorithm>
#include <cmath>
#include <map>
#include <queue>
#include <set>
#include <sstream>
#include <unordered_map>

#include <CGAL/Arr_curve_data_traits_2.h>
#include <CGAL/Arr_extended_dcel.h>
#include <CGAL/Arr_segment_traits_2.h>
#include <CGAL/Arrangement_2.h>
#include <CGAL/Exact_predicates_exact_constructions_kernel.h>
#include <CGAL/Interval_nt.h>
#include <CGAL/Polygon_2_algorithms.h>
#include <CGAL/Surface_sweep_2_algorithms.h>

#include "xsect/common/errors.h"
#include "xsect/sections/validate.h"

namespace xsect::sections {
namespace {

using K = CGAL::Epeck;
using EPoint = K::Point_2;
using ESegment = K::Segment_2;

/// Coverage weights an edge carries, oriented left-to-right (lexicographic xy): the weight
/// of the polygons whose interior lies to the left of the edge so oriented. `a` counts
/// regions (or rings of one polygon), `b` counts known-region polygons.
struct Weight {
  int a = 0, b = 0;
};
struct MergeWeight {
  Weight operator()(const Weight& x, const Weight& y) const { return {x.a + y.a, x.b + y.b}; }
};
struct FaceCoverage {
  int a = 0, b = 0;
  bool seen = false;
};

using SegTraits = CGAL::Arr_segment_traits_2<K>;
using Traits = CGAL::Arr_curve_data_traits_2<SegTraits, Weight, MergeWeight>;
using Dcel = CGAL::Arr_face_extended_dcel<Traits, FaceCoverage>;
using Arrangement = CGAL::Arrangement_2<Traits, Dcel>;

std::string fmt(double x) {
  std::ostringstream s;
  s.precision(10);
  s << (x == 0 ? 0.0 : x);  // no "-0"
  return s.str();
}
std::string fmt(const Point2& p) { return "(" + fmt(p.x) + ", " + fmt(p.y) + ")"; }

EPoint to_exact(const Point2& p) { return EPoint(p.x, p.y); }

/// An exact affine map of (x, y) in one section's frame to (s, t) in another's.
struct InPlaneMap {
  K::FT m[2][3];  ///< s = m[0][0] x + m[0][1] y + m[0][2], t likewise with m[1]
  EPoint operator()(const Point2& p) const {
    const K::FT x(p.x), y(p.y);
    return EPoint(m[0][0] * x + m[0][1] * y + m[0][2], m[1][0] * x + m[1][1] * y + m[1][2]);
  }
};

/// One oriented ring (interior on its left, after `map` if any) with its coverage weights.
struct WeightedRing {
  const Ring2* ring;
  Weight w;
  const InPlaneMap* map = nullptr;  ///< vertices taken through it (default: as given)
};

/// Faces whose coverage `bad(a, b)` rejects: returns a point on the boundary of the first
/// such face (for the message), or nothing when every face is fine.
/// Cost: O((n + k) log n) for n edges with k crossings, then O(n + k) for the walk.
template <class Bad>
std::optional<EPoint> find_bad_face(const std::vector<WeightedRing>& rings, Bad bad) {
  std::vector<Traits::Curve_2> curves;
  std::size_t n = 0;
  for (const auto& r : rings) n += r.ring->size();
  curves.reserve(n);
  for (const auto& r : rings) {
    const Ring2& ring = *r.ring;
    for (std::size_t i = 0; i < ring.size(); ++i) {
      const Point2& a = ring[i];
      const Point2& b = ring[(i + 1) % ring.size()];
      const EPoint p = r.map ? (*r.map)(a) : to_exact(a);
      const EPoint q = r.map ? (*r.map)(b) : to_exact(b);
      const bool left_to_right = CGAL::compare_xy(p, q) == CGAL::SMALLER;
      const Weight w = left_to_right ? r.w : Weight{-r.w.a, -r.w.b};
      curves.emplace_back(ESegment(p, q), w);
    }
  }
  Arrangement arr;
  CGAL::insert(arr, curves.begin(), curves.end());

  std::queue<Arrangement::Face_handle> todo;
  auto start = arr.unbounded_face();
  start->set_data({0, 0, true});
  todo.push(start);
  auto visit_ccb = [&](Arrangement::Ccb_halfedge_circulator first,
                       const FaceCoverage& here) -> std::optional<EPoint> {
    auto h = first;
    do {
      const Weight d = h->curve().data();
      // The curve's left side is the halfedge's face iff both run left to right.
      const int sign = h->direction() == CGAL::ARR_LEFT_TO_RIGHT ? -1 : 1;
      FaceCoverage there{here.a + sign * d.a, here.b + sign * d.b, true};
      auto g = h->twin()->face();
      if (!g->data().seen) {
        g->set_data(there);
        if (bad(there.a, there.b)) return h->source()->point();
        todo.push(g);
      } else {
        XSECT_CHECK(g->data().a == there.a && g->data().b == there.b,
                    "coverage arrangement inconsistent (rings not closed?)");
      }
    } while (++h != first);
    return std::nullopt;
  };
  while (!todo.empty()) {
    auto f = todo.front();
    todo.pop();
    const FaceCoverage here = f->data();
    if (f->has_outer_ccb())
      if (auto p = visit_ccb(f->outer_ccb(), here)) return p;
    for (auto it = f->inner_ccbs_begin(); it != f->inner_ccbs_end(); ++it)
      if (auto p = visit_ccb(*it, here)) return p;
  }
  return std::nullopt;
}

struct Ctx {
  const std::string& file;
  ReadNotes* notes;
  /// The section being checked (set by the section loop): places in messages are given in
  /// its (u, v) frame and in world coordinates.
  mutable const Section* section = nullptr;
  std::string at(const Point2& p) const {
    std::string s = "(u, v) = " + fmt(p);
    if (section) {
      const Point3 q = section->to_world(p);
      s += " (world " + fmt(q.x) + ", " + fmt(q.y) + ", " + fmt(q.z) + ")";
    }
    return s;
  }
  std::string at(const EPoint& p) const { return at(Point2{CGAL::to_double(p.x()), CGAL::to_double(p.y())}); }
  [[noreturn]] void fail(const std::optional<std::string>& section, const std::string& field,
                         const std::string& problem, const std::string& hint = {}) const {
    throw InputError(file, section, field, problem, hint);
  }
  void note(const std::string& msg) const {
    if (notes) notes->messages.push_back((file.empty() ? std::string("input") : file) + ": " + msg);
  }
};

bool finite(const Point3& p) { return std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z); }

/// Per-section repair counters, reported as one note per section.
struct RepairCount {
  std::size_t duplicates = 0, closing = 0, reversed = 0, pinches = 0, spikes = 0;
};

/// Removes consecutive duplicate vertices and repeated closing vertices.
void clean_ring(Ring2& r, RepairCount& rep) {
  Ring2 out;
  out.reserve(r.size());
  for (const Point2& p : r) {
    if (!out.empty() && out.back() == p) {
      ++rep.duplicates;
      continue;
    }
    out.push_back(p);
  }
  while (out.size() > 1 && out.front() == out.back()) {
    out.pop_back();
    ++rep.closing;
  }
  r = std::move(out);
}

bool lex_less(const Point2& a, const Point2& b) { return a.x < b.x || (a.x == b.x && a.y < b.y); }

/// Splits a ring that passes more than once through a vertex (a pinch) into loops that
/// do not; loops of two vertices (zero-area spikes) are dropped and counted.
/// Cost: O(n log n).
std::vector<Ring2> split_pinches(const Ring2& r, RepairCount& rep) {
  std::vector<Ring2> loops;
  Ring2 stack;
  std::map<Point2, std::size_t, bool (*)(const Point2&, const Point2&)> at(lex_less);
  for (const Point2& p : r) {
    auto it = at.find(p);
    if (it == at.end()) {
      at.emplace(p, stack.size());
      stack.push_back(p);
      continue;
    }
    const std::size_t k = it->second;  // loop stack[k..] closes at p
    Ring2 loop(stack.begin() + static_cast<std::ptrdiff_t>(k), stack.end());
    for (std::size_t i = k + 1; i < stack.size(); ++i) at.erase(stack[i]);
    stack.resize(k + 1);
    ++rep.pinches;
    if (loop.size() >= 3) loops.push_back(std::move(loop));
    else ++rep.spikes;
  }
  if (stack.size() >= 3 || loops.empty()) loops.push_back(std::move(stack));
  else ++rep.spikes;
  return loops;
}

K::FT ring_area_exact(const Ring2& r) {
  std::vector<EPoint> pts;
  pts.reserve(r.size());
  for (const auto& q : r) pts.push_back(to_exact(q));
  return CGAL::polygon_area_2(pts.begin(), pts.end(), K());
}

/// Is (a part of) ring `inner` inside ring `outer`? Tests the first vertex of `inner` that
/// is not on `outer`'s boundary (then edge midpoints). Exact.
bool ring_inside(const Ring2& inner, const Ring2& outer) {
  std::vector<EPoint> o;
  for (const auto& q : outer) o.push_back(to_exact(q));
  auto side = [&](const EPoint& p) { return CGAL::bounded_side_2(o.begin(), o.end(), p, K()); };
  for (const auto& q : inner) {
    const auto b = side(to_exact(q));
    if (b != CGAL::ON_BOUNDARY) return b == CGAL::ON_BOUNDED_SIDE;
  }
  for (std::size_t i = 0; i < inner.size(); ++i) {
    const auto b = side(CGAL::midpoint(to_exact(inner[i]), to_exact(inner[(i + 1) % inner.size()])));
    if (b != CGAL::ON_BOUNDARY) return b == CGAL::ON_BOUNDED_SIDE;
  }
  return false;
}

/// Repairs pinched rings (a ring through the same vertex twice, as CSL files have): the
/// outer ring's loops with the ring's own orientation become outer rings, loops of the
/// opposite orientation become holes touching it at the pinch; a pinched hole becomes
/// several holes. Returns one polygon per outer loop, holes assigned by containment.
std::vector<Polygon2WithHoles> split_pinched_polygon(const Ctx& c, const std::string& sid,
                                                    const std::string& field,
                                                    Polygon2WithHoles p, RepairCount& rep) {
  auto finite_ring = [&](const Ring2& r, const std::string& f) {
    for (const Point2& q : r)
      if (!std::isfinite(q.x) || !std::isfinite(q.y)) c.fail(sid, f, "vertex " + fmt(q) + " is not finite");
  };
  finite_ring(p.outer, field + ".outer");
  for (std::size_t k = 0; k < p.holes.size(); ++k) finite_ring(p.holes[k], field + ".holes[" + std::to_string(k) + "]");
  clean_ring(p.outer, rep);
  for (auto& h : p.holes) clean_ring(h, rep);
  const std::size_t before = rep.pinches;
  std::vector<Ring2> outers = split_pinches(p.outer, rep);
  std::vector<std::vector<Ring2>> hole_loops;
  for (const auto& h : p.holes) hole_loops.push_back(split_pinches(h, rep));
  if (rep.pinches == before) return {std::move(p)};
  std::vector<Ring2> holes;
  if (outers.size() > 1) {
    const CGAL::Sign total = CGAL::sign(ring_area_exact(p.outer));
    if (total == CGAL::ZERO) c.fail(sid, field + ".outer", "pinched ring has zero area");
    std::vector<Ring2> keep;
    for (auto& l : outers) {
      const CGAL::Sign sg = CGAL::sign(ring_area_exact(l));
      if (sg == CGAL::ZERO) c.fail(sid, field + ".outer", "pinched ring has a zero-area loop at " + c.at(l[0]));
      (sg == total ? keep : holes).push_back(std::move(l));
    }
    outers = std::move(keep);
  }
  for (std::size_t k = 0; k < hole_loops.size(); ++k) {
    const CGAL::Sign total = CGAL::sign(ring_area_exact(p.holes[k]));
    for (auto& l : hole_loops[k]) {
      if (hole_loops[k].size() > 1 && CGAL::sign(ring_area_exact(l)) != total)
        c.fail(sid, field + ".holes[" + std::to_string(k) + "]",
               "pinched hole encloses an island at " + c.at(l[0]), "make the island its own region");
      holes.push_back(std::move(l));
    }
  }
  std::vector<Polygon2WithHoles> out;
  for (auto& o : outers) out.push_back({std::move(o), {}});
  for (auto& h : holes) {
    std::size_t i = 0;
    if (out.size() > 1) {
      while (i < out.size() && !ring_inside(h, out[i].outer)) ++i;
      if (i == out.size())
        c.fail(sid, field, "hole (after splitting pinched rings) at " + c.at(h[0]) + " is inside no outer ring");
    }
    out[i].holes.push_back(std::move(h));
  }
  return out;
}

/// Cleans one ring (duplicates, closing vertex, orientation) and refuses degenerate or
/// self-intersecting rings. `want_ccw`: outer rings (true) or holes (false).
/// Cost: O(n log n) (CGAL's sweep-line simplicity test), exact.
void check_ring(const Ctx& c, const std::string& sid, const std::string& field, Ring2& r,
                bool want_ccw, RepairCount& rep) {
  for (const Point2& p : r)
    if (!std::isfinite(p.x) || !std::isfinite(p.y))
      c.fail(sid, field, "vertex " + fmt(p) + " is not finite");
  clean_ring(r, rep);
  if (r.size() < 3)
    c.fail(sid, field, "ring has " + std::to_string(r.size()) + " distinct vertices (need 3)");
  std::vector<EPoint> pts;
  pts.reserve(r.size());
  for (const Point2& p : r) pts.push_back(to_exact(p));
  {
    // All vertices on one line: zero area (refused before simplicity, for a clear message).
    std::size_t j = 1;
    while (j < pts.size() && pts[j] == pts[0]) ++j;
    bool collinear = true;
    for (std::size_t i = j + 1; i < pts.size() && collinear; ++i)
      collinear = CGAL::collinear(pts[0], pts[j], pts[i]);
    if (collinear) c.fail(sid, field, "ring has zero area (all vertices on one line)");
  }
  if (!CGAL::is_simple_2(pts.begin(), pts.end(), K())) {
    // Name a place: a proper crossing, or a vertex the ring passes through twice.
    std::vector<ESegment> segs;
    for (std::size_t i = 0; i < pts.size(); ++i) segs.emplace_back(pts[i], pts[(i + 1) % pts.size()]);
    std::vector<EPoint> xs;
    CGAL::compute_intersection_points(segs.begin(), segs.end(), std::back_inserter(xs));
    std::string where;
    if (!xs.empty()) {
      where = "crosses itself at " + c.at(xs.front());
    } else {
      std::vector<Point2> sorted = r;
      std::sort(sorted.begin(), sorted.end(),
                [](const Point2& a, const Point2& b) { return a.x < b.x || (a.x == b.x && a.y < b.y); });
      auto dup = std::adjacent_find(sorted.begin(), sorted.end());
      where = dup != sorted.end() ? "passes twice through vertex " + c.at(*dup)
                                  : "is degenerate (collinear overlapping edges)";
    }
    c.fail(sid, field, "ring is self-intersecting: it " + where,
           "split it into simple rings, or fix the tracing");
  }
  const CGAL::Sign area = CGAL::sign(CGAL::polygon_area_2(pts.begin(), pts.end(), K()));
  if (area == CGAL::ZERO) c.fail(sid, field, "ring has zero area");
  if ((area == CGAL::POSITIVE) != want_ccw) {
    std::reverse(r.begin(), r.end());
    ++rep.reversed;
  }
}

/// Validates one polygon with holes: rings, holes inside the outer ring, holes pairwise
/// interior-disjoint, nonzero area.
void check_polygon(const Ctx& c, const std::string& sid, const std::string& field,
                   Polygon2WithHoles& p, RepairCount& rep) {
  check_ring(c, sid, field + ".outer", p.outer, true, rep);
  for (std::size_t k = 0; k < p.holes.size(); ++k)
    check_ring(c, sid, field + ".holes[" + std::to_string(k) + "]", p.holes[k], false, rep);
  if (p.holes.empty()) return;
  auto outside_01 = [](int a, int) { return a < 0 || a > 1; };
  std::vector<WeightedRing> all{{&p.outer, {1, 0}}};
  for (const auto& h : p.holes) all.push_back({&h, {1, 0}});
  if (auto at = find_bad_face(all, outside_01)) {
    // Error path: find which hole(s).
    for (std::size_t k = 0; k < p.holes.size(); ++k)
      if (auto q = find_bad_face({{&p.outer, {1, 0}}, {&p.holes[k], {1, 0}}}, outside_01))
        c.fail(sid, field + ".holes[" + std::to_string(k) + "]",
               "hole is not inside the outer ring (near " + c.at(*q) + ")");
    for (std::size_t k = 0; k < p.holes.size(); ++k)
      for (std::size_t l = k + 1; l < p.holes.size(); ++l)
        if (auto q = find_bad_face({{&p.outer, {1, 0}}, {&p.holes[k], {1, 0}}, {&p.holes[l], {1, 0}}},
                                   outside_01))
          c.fail(sid, field + ".holes[" + std::to_string(k) + "]",
                 "hole overlaps holes[" + std::to_string(l) + "] (near " + c.at(*q) + ")");
    c.fail(sid, field + ".holes", "holes overlap or leave the outer ring (near " + c.at(*at) + ")");
  }
  // Interior-disjoint holes inside the outer ring: the area is outer minus holes.
  K::FT area = ring_area_exact(p.outer);
  for (const auto& h : p.holes) area += ring_area_exact(h);  // holes are clockwise: negative
  if (CGAL::sign(area) != CGAL::POSITIVE)
    c.fail(sid, field, "polygon has zero area (its holes cover the outer ring)");
}

struct Bbox2 {
  double x0, y0, x1, y1;
};
Bbox2 bbox(const Polygon2WithHoles& p) {
  Bbox2 b{p.outer[0].x, p.outer[0].y, p.outer[0].x, p.outer[0].y};
  for (const auto& q : p.outer) {
    b.x0 = std::min(b.x0, q.x);
    b.y0 = std::min(b.y0, q.y);
    b.x1 = std::max(b.x1, q.x);
    b.y1 = std::max(b.y1, q.y);
  }
  return b;
}
bool boxes_overlap(const Bbox2& a, const Bbox2& b) {
  return a.x0 < b.x1 && b.x0 < a.x1 && a.y0 < b.y1 && b.y0 < a.y1;
}

void push_rings(std::vector<WeightedRing>& out, const Polygon2WithHoles& p, Weight w,
                const InPlaneMap* map = nullptr) {
  out.push_back({&p.outer, w, map});
  for (const auto& h : p.holes) out.push_back({&h, w, map});
}

/// Regions interior-disjoint, known polygons interior-disjoint, regions inside known.
void check_section_overlaps(const Ctx& c, const Section& s) {
  const bool has_known = s.known.has_value();
  if (s.regions.size() < 2 && !has_known) return;
  std::vector<WeightedRing> rings;
  for (const auto& r : s.regions) push_rings(rings, r.shape, {1, 0});
  if (has_known)
    for (const auto& k : *s.known) push_rings(rings, k, {0, 1});
  auto bad = [has_known](int a, int b) { return a > 1 || b > 1 || (has_known && a > b); };
  const auto at = find_bad_face(rings, bad);
  if (!at) return;
  // Error path: name the culprits (pairwise, bounding boxes first).
  auto over = [](int a, int) { return a > 1; };
  const auto n = s.regions.size();
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t j = i + 1; j < n; ++j) {
      if (!boxes_overlap(bbox(s.regions[i].shape), bbox(s.regions[j].shape))) continue;
      std::vector<WeightedRing> two;
      push_rings(two, s.regions[i].shape, {1, 0});
      push_rings(two, s.regions[j].shape, {1, 0});
      if (auto q = find_bad_face(two, over))
        c.fail(s.id, "regions[" + std::to_string(i) + "]",
               "overlaps regions[" + std::to_string(j) + "] (near " + c.at(*q) + ")",
               "regions must share boundary edges, not area");
    }
  if (has_known) {
    const auto& known = *s.known;
    for (std::size_t i = 0; i < known.size(); ++i)
      for (std::size_t j = i + 1; j < known.size(); ++j) {
        std::vector<WeightedRing> two;
        push_rings(two, known[i], {1, 0});
        push_rings(two, known[j], {1, 0});
        if (auto q = find_bad_face(two, over))
          c.fail(s.id, "known[" + std::to_string(i) + "]",
                 "overlaps known[" + std::to_string(j) + "] (near " + c.at(*q) + ")");
      }
    for (std::size_t i = 0; i < n; ++i) {
      std::vector<WeightedRing> two;
      push_rings(two, s.regions[i].shape, {1, 0});
      for (const auto& k : known) push_rings(two, k, {0, 1});
      if (auto q = find_bad_face(two, [](int a, int b) { return a > b; }))
        c.fail(s.id, "regions[" + std::to_string(i) + "]",
               "region leaves the known region (near " + c.at(*q) + ")",
               "clip regions to the known region");
    }
  }
  c.fail(s.id, "regions", "regions overlap or leave the known region (near " + c.at(*at) + ")");
}

/// Gram-Schmidt within tolerance; refuses axes beyond it.
void check_axes(const Ctx& c, Section& s, const ValidateOptions& opt) {
  if (!finite(s.origin)) c.fail(s.id, "origin", "not finite");
  if (!finite(s.u)) c.fail(s.id, "u", "not finite");
  if (!finite(s.v)) c.fail(s.id, "v", "not finite");
  const double nu = norm(s.u), nv = norm(s.v);
  const double uv = dot(s.u, s.v) / ((nu > 0 && nv > 0) ? nu * nv : 1.0);
  const double tol = opt.axis_repair_tolerance;
  if (!(std::fabs(nu - 1) <= tol))
    c.fail(s.id, "u", "not unit length (|u| = " + fmt(nu) + ")", "repair limit " + fmt(tol));
  if (!(std::fabs(nv - 1) <= tol))
    c.fail(s.id, "v", "not unit length (|v| = " + fmt(nv) + ")", "repair limit " + fmt(tol));
  if (!(std::fabs(uv) <= tol))
    c.fail(s.id, "v", "not orthogonal to u (cos = " + fmt(uv) + ")", "repair limit " + fmt(tol));
  // Below this the axes are unit and orthogonal to double precision: nothing to repair.
  constexpr double kRounding = 1e-12;
  if (std::fabs(nu - 1) <= kRounding && std::fabs(nv - 1) <= kRounding && std::fabs(uv) <= kRounding)
    return;
  const Vector3 u = (1.0 / nu) * s.u;
  Vector3 v = s.v - dot(s.v, u) * u;
  v = (1.0 / norm(v)) * v;
  c.note("section '" + s.id + "': re-orthonormalised u, v (|u| = " + fmt(nu) + ", |v| = " +
         fmt(nv) + ", cos = " + fmt(uv) + ")");
  s.u = u;
  s.v = v;
}

void check_labels(const Ctx& c, const SectionSet& s) {
  std::set<Label> ids;
  for (std::size_t i = 0; i < s.labels.size(); ++i) {
    const auto& l = s.labels[i];
    const std::string f = "labels[" + std::to_string(i) + "]";
    if (l.id < 0) c.fail(std::nullopt, f + ".id", "negative label id " + std::to_string(l.id));
    if (!ids.insert(l.id).second)
      c.fail(std::nullopt, f + ".id", "duplicate label id " + std::to_string(l.id));
    for (int k = 0; k < 3; ++k)
      if (!(l.color[k] >= 0.0 && l.color[k] <= 1.0))
        c.fail(std::nullopt, f + ".color", "component " + fmt(l.color[k]) + " outside [0, 1]");
  }
}

/// Every vertex of the section inside the box, exactly: origin + s u + t v in exact
/// arithmetic against the box's doubles.
void check_in_box(const Ctx& c, const Section& s, const Box3& box) {
  using FT = K::FT;
  const FT o[3] = {s.origin.x, s.origin.y, s.origin.z};
  const FT u[3] = {s.u.x, s.u.y, s.u.z};
  const FT v[3] = {s.v.x, s.v.y, s.v.z};
  const double lo[3] = {box.min.x, box.min.y, box.min.z};
  const double hi[3] = {box.max.x, box.max.y, box.max.z};
  auto check = [&](const Ring2& r, const std::string& field) {
    for (const Point2& p : r) {
      const FT a(p.x), b(p.y);
      for (int k = 0; k < 3; ++k) {
        const FT w = o[k] + a * u[k] + b * v[k];
        if (w < lo[k] || w > hi[k]) {
          c.fail(s.id, field,
                 "vertex " + c.at(p) + " lies outside the box",
                 "grow the box or drop it to let xsect derive one");
        }
      }
    }
  };
  auto check_poly = [&](const Polygon2WithHoles& p, const std::string& field) {
    check(p.outer, field + ".outer");
    for (std::size_t k = 0; k < p.holes.size(); ++k)
      check(p.holes[k], field + ".holes[" + std::to_string(k) + "]");
  };
  for (std::size_t j = 0; j < s.regions.size(); ++j)
    check_poly(s.regions[j].shape, "regions[" + std::to_string(j) + "]");
  if (s.known)
    for (std::size_t j = 0; j < s.known->size(); ++j)
      check_poly((*s.known)[j], "known[" + std::to_string(j) + "]");
}

using V3 = K::Vector_3;
V3 exact(const Vector3& a) { return V3(a.x, a.y, a.z); }

/// Exactly the same plane as the core builds it (pieces.cpp make_frame): the planes
/// { unit_normal()·(y - origin) = 0 } of a and b coincide, the unit normals (doubles taken
/// as exact) being parallel and b's origin on a's plane. No tolerance: planes that differ
/// in the last bit are different planes (docs/sections.md).
bool same_plane(const Section& a, const Section& b) {
  using IA = CGAL::Interval_nt<true>;  // sets its own rounding mode: rigorous bounds
  const Vector3 da = a.unit_normal(), db = b.unit_normal();
  const IA ax(da.x), ay(da.y), az(da.z), bx(db.x), by(db.y), bz(db.z);
  auto excludes_zero = [](const IA& x) { return x.inf() > 0 || x.sup() < 0; };
  // Rigorous interval filters decide most pairs (an interval that excludes 0 is a proof,
  // not a tolerance); only pairs they cannot decide are evaluated exactly. Equal or
  // opposite doubles (parallel stacks, repeated frames) are parallel.
  const bool equal = (da.x == db.x && da.y == db.y && da.z == db.z) ||
                     (da.x == -db.x && da.y == -db.y && da.z == -db.z);
  if (!equal) {
    if (excludes_zero(ay * bz - az * by) || excludes_zero(az * bx - ax * bz) || excludes_zero(ax * by - ay * bx))
      return false;
    if (CGAL::cross_product(exact(da), exact(db)) != CGAL::NULL_VECTOR) return false;
  }
  const IA h = ax * (IA(b.origin.x) - IA(a.origin.x)) + ay * (IA(b.origin.y) - IA(a.origin.y)) +
               az * (IA(b.origin.z) - IA(a.origin.z));
  if (excludes_zero(h)) return false;
  return CGAL::is_zero(exact(da) * (exact(b.origin) - exact(a.origin)));
}

/// The exact map of b's (x, y) to a's (s, t) for two sections on the same plane: the point
/// of b's plane with s_b = x, t_b = y, h_b = 0 (the core's lifting, pieces.cpp) taken to
/// s_a = u_a·(y - o_a), t_a = v_a·(y - o_a). `reverses` when the map flips orientation.
InPlaneMap in_plane_map(const Section& a, const Section& b, bool& reverses) {
  const V3 u = exact(b.u), v = exact(b.v), n = exact(b.unit_normal());
  const K::FT det = CGAL::determinant(u, v, n);
  // Columns of the inverse of the matrix with rows u, v, n: (v x n, n x u, u x v) / det.
  const V3 c0 = CGAL::cross_product(v, n) / det, c1 = CGAL::cross_product(n, u) / det;
  const V3 d = exact(b.origin) - exact(a.origin), ua = exact(a.u), va = exact(a.v);
  InPlaneMap m;
  m.m[0][0] = ua * c0, m.m[0][1] = ua * c1, m.m[0][2] = ua * d;
  m.m[1][0] = va * c0, m.m[1][1] = va * c1, m.m[1][2] = va * d;
  reverses = CGAL::is_negative(m.m[0][0] * m.m[1][1] - m.m[0][1] * m.m[1][0]);
  return m;
}

/// Two sections on exactly the same plane must agree where both are known (a full
/// section's known region is the whole plane): the core lets the earlier one win there, so
/// a different image of the later one would silently not be interpolated. Identical images
/// on the overlap (e.g. repeated frames of an unmoved probe) are accepted.
/// Cost: per pair of sections an interval test (exact only where it cannot decide); one
/// coverage arrangement of both sections' rings only for pairs on the same plane.
void check_same_plane(const Ctx& c, const SectionSet& s) {
  const auto n = s.sections.size();
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t j = i + 1; j < n; ++j) {
      const Section &a = s.sections[i], &b = s.sections[j];
      if (!same_plane(a, b)) continue;
      // Coverage weights: channel a holds section a's label (regions are disjoint, so the
      // sum over the regions covering a face is its label; labels renumbered 1..k, 0 stays
      // 0) plus M on a's known region; channel b likewise for section b, mapped into a's
      // frame. A face known to both with different labels is a conflict.
      std::map<Label, int> code{{0, 0}};
      for (const Section* x : {&a, &b})
        for (const auto& r : x->regions) code.emplace(r.label, int(code.size()));
      const int M = int(code.size());
      bool reverses = false;
      const InPlaneMap m = in_plane_map(a, b, reverses);
      const int sb = reverses ? -1 : 1;
      std::vector<WeightedRing> rings;
      for (const auto& r : a.regions) push_rings(rings, r.shape, {code[r.label], 0});
      for (const auto& r : b.regions) push_rings(rings, r.shape, {0, sb * code[r.label]}, &m);
      if (a.known)
        for (const auto& k : *a.known) push_rings(rings, k, {M, 0});
      if (b.known)
        for (const auto& k : *b.known) push_rings(rings, k, {0, sb * M}, &m);
      const bool full_a = !a.known, full_b = !b.known;
      auto conflict = [M, full_a, full_b](int x, int y) {
        const bool ka = full_a || x >= M, kb = full_b || y >= M;
        return ka && kb && (x >= M ? x - M : x) != (y >= M ? y - M : y);
      };
      const std::optional<EPoint> q = find_bad_face(rings, conflict);
      if (!q) continue;
      const Point3 at = a.to_world({CGAL::to_double(q->x()), CGAL::to_double(q->y())});
      const std::string full = full_a && full_b ? "both are full sections"
                               : full_a         ? "'" + a.id + "' is a full section"
                               : full_b         ? "'" + b.id + "' is a full section"
                                                : "their known regions overlap";
      c.fail(b.id, b.known ? "known" : "origin",
             "lies on the same plane as section '" + a.id + "' (exactly, after normalising u x v), " +
                 full + " and their images differ there (near world " + fmt(at.x) + ", " +
                 fmt(at.y) + ", " + fmt(at.z) + ")",
             "on one plane give one image: merge the sections, or make their known regions disjoint");
    }
}

}  // namespace

void validate_sections(SectionSet& s, const std::string& source_name, ReadNotes* notes,
                       const ValidateOptions& opt) {
  const Ctx c{source_name, notes};
  if (s.units != "mm") c.fail(std::nullopt, "units", "unsupported units \"" + s.units + "\"");
  if (s.sections.empty()) c.fail(std::nullopt, "sections", "no sections", "nothing to reconstruct");
  check_labels(c, s);
  if (s.box) {
    if (!finite(s.box->min) || !finite(s.box->max)) c.fail(std::nullopt, "box", "not finite");
    if (!(s.box->min.x < s.box->max.x && s.box->min.y < s.box->max.y && s.box->min.z < s.box->max.z))
      c.fail(std::nullopt, "box", "min must be below max in x, y and z");
  }
  std::set<std::string> ids;
  std::size_t empty_sections = 0;
  for (std::size_t i = 0; i < s.sections.size(); ++i) {
    Section& sec = s.sections[i];
    if (sec.id.empty())
      c.fail(std::nullopt, "sections[" + std::to_string(i) + "].id", "empty section id");
    if (!ids.insert(sec.id).second) c.fail(sec.id, "id", "duplicate section id");
    check_axes(c, sec, opt);
    c.section = &sec;  // places in this section's messages: (u, v) and world
    RepairCount rep;
    {
      std::vector<Region> split;
      split.reserve(sec.regions.size());
      for (std::size_t j = 0; j < sec.regions.size(); ++j) {
        const std::string f = "regions[" + std::to_string(j) + "]";
        for (auto& poly : split_pinched_polygon(c, sec.id, f, std::move(sec.regions[j].shape), rep))
          split.push_back({sec.regions[j].label, std::move(poly)});
      }
      sec.regions = std::move(split);
      if (sec.known) {
        std::vector<Polygon2WithHoles> known;
        for (std::size_t j = 0; j < sec.known->size(); ++j)
          for (auto& poly : split_pinched_polygon(c, sec.id, "known[" + std::to_string(j) + "]",
                                                  std::move((*sec.known)[j]), rep))
            known.push_back(std::move(poly));
        sec.known = std::move(known);
      }
    }
    for (std::size_t j = 0; j < sec.regions.size(); ++j) {
      Region& r = sec.regions[j];
      const std::string f = "regions[" + std::to_string(j) + "]";
      if (r.label < 0)
        c.fail(sec.id, f + ".label", "negative label " + std::to_string(r.label));
      if (r.label != 0 && !s.find_label(r.label))
        c.fail(sec.id, f + ".label", "label " + std::to_string(r.label) + " is not in the label table",
               "add it to \"labels\"");
      check_polygon(c, sec.id, f, r.shape, rep);
    }
    if (sec.known) {
      if (sec.known->empty())
        c.fail(sec.id, "known", "empty known region", "omit \"known\" for a full section");
      for (std::size_t j = 0; j < sec.known->size(); ++j)
        check_polygon(c, sec.id, "known[" + std::to_string(j) + "]", (*sec.known)[j], rep);
    }
    check_section_overlaps(c, sec);
    if (s.box) check_in_box(c, sec, *s.box);
    if (sec.regions.empty()) ++empty_sections;
    if (rep.duplicates || rep.closing || rep.reversed || rep.pinches) {
      std::string m = "section '" + sec.id + "': repaired";
      if (rep.duplicates) m += " " + std::to_string(rep.duplicates) + " duplicate vertices removed;";
      if (rep.closing) m += " " + std::to_string(rep.closing) + " repeated closing vertices removed;";
      if (rep.pinches)
        m += " " + std::to_string(rep.pinches) + " pinched rings split at a repeated vertex" +
             (rep.spikes ? " (" + std::to_string(rep.spikes) + " zero-area spikes dropped)" : std::string()) + ";";
      if (rep.reversed)
        m += " " + std::to_string(rep.reversed) + " rings reversed (outer CCW, holes CW);";
      m.pop_back();
      c.note(m);
    }
  }
  c.section = nullptr;  // checks across sections give world places themselves
  check_same_plane(c, s);
  if (empty_sections)
    c.note(std::to_string(empty_sections) + " section(s) without regions: all background (label 0)");
}

}  // namespace xsect::sections
