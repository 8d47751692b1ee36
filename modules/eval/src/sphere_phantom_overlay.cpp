// Exact overlay of labelled polygons for the sphere phantom (CGAL Arrangement_2, Epeck).
// The only CGAL translation unit of the phantom.
#include <CGAL/Arr_curve_data_traits_2.h>
#include <CGAL/Arr_extended_dcel.h>
#include <CGAL/Arr_segment_traits_2.h>
#include <CGAL/Arrangement_2.h>
#include <CGAL/Exact_predicates_exact_constructions_kernel.h>

#include <algorithm>
#include <deque>
#include <map>
#include <unordered_set>
#include <utility>

#include "phantom_overlay.h"
#include "xsect/common/errors.h"

namespace xsect::eval::detail {
namespace {

using K = CGAL::Epeck;
using SegTraits = CGAL::Arr_segment_traits_2<K>;

// Overlapping pieces of two rings' boundaries carry both rings' bits.
struct OrBits {
  unsigned operator()(unsigned a, unsigned b) const { return a | b; }
};
using Traits = CGAL::Arr_curve_data_traits_2<SegTraits, unsigned, OrBits>;
// vertex: index into the rounded points; face: label bits (kUnset until reached).
using Dcel = CGAL::Arr_extended_dcel<Traits, int, bool, unsigned>;
using Arr = CGAL::Arrangement_2<Traits, Dcel>;
using PlainArr = CGAL::Arrangement_2<SegTraits>;

constexpr unsigned kKnownBit = 1u << 31;
constexpr unsigned kUnset = ~0u;

void add_ring(const Ring2& r, unsigned bits, std::vector<Traits::Curve_2>& out) {
  const std::size_t n = r.size();
  XSECT_CHECK(n >= 3, "phantom ring with fewer than 3 vertices");
  std::vector<K::Point_2> p;
  p.reserve(n);
  for (const auto& q : r) p.emplace_back(q.x, q.y);
  for (std::size_t i = 0; i < n; ++i) {
    const auto& a = p[i];
    const auto& b = p[(i + 1) % n];
    XSECT_CHECK(r[i] != r[(i + 1) % n], "phantom ring with a repeated vertex");
    out.emplace_back(SegTraits::Curve_2(a, b), bits);
  }
}

Point2 round_once(const K::Point_2& p) {
  // Exact value first, so every vertex is rounded from its exact coordinates.
  return {CGAL::to_double(CGAL::exact(p.x())), CGAL::to_double(CGAL::exact(p.y()))};
}

// Neighbour indices around every vertex, in the circulator's (clockwise) order.
template <class A, class IndexOf>
std::vector<int> neighbours(typename A::Vertex_const_handle v, IndexOf index_of) {
  std::vector<int> out;
  auto c = v->incident_halfedges();
  const auto first = c;
  do {
    out.push_back(index_of(c->source()));
    ++c;
  } while (c != first);
  return out;
}

bool same_cycle(const std::vector<int>& a, const std::vector<int>& b) {
  if (a.size() != b.size()) return false;
  if (a.empty()) return true;
  const auto it = std::find(b.begin(), b.end(), a[0]);
  if (it == b.end()) return false;
  const std::size_t off = static_cast<std::size_t>(it - b.begin());
  for (std::size_t i = 0; i < a.size(); ++i)
    if (a[i] != b[(i + off) % b.size()]) return false;
  return true;
}

}  // namespace

PhantomOverlay phantom_overlay(const std::vector<PhantomRing>& rings,
                               const std::optional<Ring2>& known) {
  PhantomOverlay out;
  std::vector<Traits::Curve_2> curves;
  for (const auto& r : rings) {
    XSECT_CHECK(r.bits != 0 && (r.bits & kKnownBit) == 0, "phantom ring bits");
    add_ring(r.ring, r.bits, curves);
  }
  if (known) add_ring(*known, kKnownBit, curves);

  Arr arr;
  CGAL::insert(arr, curves.begin(), curves.end());

  // Labels: crossing an edge toggles membership of every ring whose boundary holds it.
  for (auto f = arr.faces_begin(); f != arr.faces_end(); ++f) f->set_data(kUnset);
  arr.unbounded_face()->set_data(0);
  std::deque<Arr::Face_handle> queue{arr.unbounded_face()};
  auto visit_ccb = [&](Arr::Face_handle f, Arr::Ccb_halfedge_circulator c) {
    const auto first = c;
    do {
      Arr::Face_handle g = c->twin()->face();
      const unsigned lbl = f->data() ^ c->curve().data();
      if (g->data() == kUnset) {
        g->set_data(lbl);
        queue.push_back(g);
      } else {
        XSECT_CHECK(g->data() == lbl, "inconsistent overlay labels (input ring not simple?)");
      }
      ++c;
    } while (c != first);
  };
  while (!queue.empty()) {
    Arr::Face_handle f = queue.front();
    queue.pop_front();
    if (!f->is_unbounded()) visit_ccb(f, f->outer_ccb());
    for (auto ic = f->inner_ccbs_begin(); ic != f->inner_ccbs_end(); ++ic) visit_ccb(f, *ic);
  }

  // Round every overlay vertex once.
  std::vector<Point2> rounded;
  rounded.reserve(arr.number_of_vertices());
  std::map<std::pair<double, double>, int> index_of_point;
  for (auto v = arr.vertices_begin(); v != arr.vertices_end(); ++v) {
    const Point2 p = round_once(v->point());
    v->set_data(static_cast<int>(rounded.size()));
    if (!index_of_point.emplace(std::make_pair(p.x, p.y), v->data()).second) {
      out.ok = false;
      out.problem = "two overlay vertices round to the same point";
      return out;
    }
    rounded.push_back(p);
  }

  // The rounded overlay must have the same combinatorics: no new crossing (same counts)
  // and the same cyclic order of neighbours at every vertex (same embedding).
  {
    std::vector<SegTraits::Curve_2> segs;
    segs.reserve(arr.number_of_edges());
    for (auto e = arr.edges_begin(); e != arr.edges_end(); ++e) {
      const Point2& a = rounded[e->source()->data()];
      const Point2& b = rounded[e->target()->data()];
      segs.emplace_back(K::Point_2(a.x, a.y), K::Point_2(b.x, b.y));
    }
    PlainArr check;
    CGAL::insert(check, segs.begin(), segs.end());
    if (check.number_of_vertices() != arr.number_of_vertices() ||
        check.number_of_edges() != arr.number_of_edges() ||
        check.number_of_faces() != arr.number_of_faces()) {
      out.ok = false;
      out.problem = "rounding to double creates a crossing";
      return out;
    }
    auto idx_check = [&](PlainArr::Vertex_const_handle v) {
      const auto it = index_of_point.find(
          {CGAL::to_double(v->point().x()), CGAL::to_double(v->point().y())});
      XSECT_CHECK(it != index_of_point.end(), "rounded overlay vertex not found");
      return it->second;
    };
    std::vector<std::vector<int>> rot(rounded.size());
    for (auto v = arr.vertices_begin(); v != arr.vertices_end(); ++v)
      if (!v->is_isolated())
        rot[v->data()] = neighbours<Arr>(v, [](Arr::Vertex_const_handle w) { return w->data(); });
    for (auto v = check.vertices_begin(); v != check.vertices_end(); ++v) {
      if (v->is_isolated()) continue;
      if (!same_cycle(neighbours<PlainArr>(v, idx_check), rot[idx_check(v)])) {
        out.ok = false;
        out.problem = "rounding to double changes the order of edges around a vertex";
        return out;
      }
    }
  }

  // Regions: the labelled faces (inside the known ring when there is one).
  auto ring_of = [&](auto c, Ring2& ring) {
    std::unordered_set<int> seen;
    const auto first = c;
    do {
      const int i = c->source()->data();
      if (!seen.insert(i).second) return false;
      ring.push_back(rounded[i]);
      ++c;
    } while (c != first);
    return true;
  };
  const unsigned ring_mask = ~kKnownBit;
  for (auto f = arr.faces_begin(); f != arr.faces_end(); ++f) {
    if (f->is_unbounded()) continue;
    const unsigned lbl = f->data();
    XSECT_CHECK(lbl != kUnset, "overlay face not reached");
    if (known && !(lbl & kKnownBit)) continue;
    if ((lbl & ring_mask) == 0) continue;
    sections::Region reg;
    reg.label = static_cast<sections::Label>(lbl & ring_mask);
    bool simple = ring_of(f->outer_ccb(), reg.shape.outer);
    for (auto ic = f->inner_ccbs_begin(); simple && ic != f->inner_ccbs_end(); ++ic) {
      reg.shape.holes.emplace_back();
      simple = ring_of(*ic, reg.shape.holes.back());
    }
    if (!simple) {
      out.ok = false;
      out.problem = "an overlay face boundary touches itself";
      out.regions.clear();
      return out;
    }
    out.regions.push_back(std::move(reg));
  }

  // Known ring, traced along the overlay edges that bound it (known side on the left).
  if (known) {
    auto on_known_boundary = [](Arr::Halfedge_const_handle h) {
      return (h->curve().data() & kKnownBit) && (h->face()->data() & kKnownBit);
    };
    std::size_t n_boundary = 0;
    Arr::Halfedge_const_handle start;
    for (auto h = arr.halfedges_begin(); h != arr.halfedges_end(); ++h)
      if (on_known_boundary(h)) {
        if (n_boundary++ == 0) start = h;
      }
    XSECT_CHECK(n_boundary >= 3, "known ring lost in the overlay");
    Ring2 ring;
    Arr::Halfedge_const_handle h = start;
    do {
      ring.push_back(rounded[h->source()->data()]);
      Arr::Halfedge_const_handle next;
      int found = 0;
      auto c = h->target()->incident_halfedges();
      const auto first = c;
      do {
        if (on_known_boundary(c->twin())) {
          next = c->twin();
          ++found;
        }
        ++c;
      } while (c != first);
      XSECT_CHECK(found == 1, "known ring boundary is not a simple cycle");
      h = next;
      XSECT_CHECK(ring.size() <= n_boundary, "known ring trace does not close");
    } while (h != start);
    XSECT_CHECK(ring.size() == n_boundary, "known ring has more than one boundary cycle");
    out.known = std::move(ring);
  }
  return out;
}

}  // namespace xsect::eval::detail
