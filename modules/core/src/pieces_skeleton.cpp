// Extended image outside a general known region K (nonconvex, with holes, several polygons):
// exterior straight skeleton faces, made exact. CGAL computes the skeleton topology (its
// own Epick kernel, exact predicates on the input); every skeleton vertex is then recomputed
// exactly as the common zero of the exact offset forms a_e - a_f of its defining edges, and
// checked to satisfy all of them; where that makes a face non-simple (nearly parallel edges),
// the worst-conditioned vertices take CGAL's point instead (docs/core-fronts.md). One
// CGAL-heavy TU.
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Partition_traits_2.h>
#include <CGAL/Polygon_2.h>
#include <CGAL/compute_outer_frame_margin.h>
#include <CGAL/create_straight_skeleton_2.h>
#include <CGAL/partition_2.h>

#include <algorithm>
#include <cmath>
#include <deque>
#include <map>
#include <optional>
#include <set>
#include <string>

#include "internal/pieces_exterior.h"
#include "xsect/common/errors.h"

namespace xsect::core::internal {
namespace {

using KI = CGAL::Exact_predicates_inexact_constructions_kernel;
using PI = KI::Point_2;
using Ss = CGAL::Straight_skeleton_2<KI>;
using Key = std::pair<std::pair<double, double>, std::pair<double, double>>;

std::pair<double, double> dbl(const Point2E& p) { return {CGAL::to_double(p.x()), CGAL::to_double(p.y())}; }
Key edge_key(const std::pair<double, double>& a, const std::pair<double, double>& b) {
  return a < b ? Key{a, b} : Key{b, a};
}

struct EdgeInfo {
  ExactAffine2 ea;  ///< the offset form, for computing
  Affine2 a;        ///< the same as lazy leaves, for the pieces
  const StraightEdge* edge = nullptr;  ///< nullptr: a frame edge (no image)
};

/// One skeleton problem: a polygon with holes whose interior is unknown space.
struct SkeletonInput {
  std::vector<const std::vector<StraightEdge>*> rings;  ///< [0] outer (CCW as K-edges reversed)
  bool frame = false;  ///< outer ring is a frame (not a K ring)
};

class Builder {
 public:
  Builder(const std::string& section, const Ring2E& domain, std::vector<LabelledConvex2>& out,
          std::vector<LabelledConvex2>* faces)
      : section_(section), domain_(domain), out_(out), faces_(faces) {}

  /// `outer` and `holes` are point rings in skeleton orientation (outer CCW, holes CW);
  /// `edges` gives, for each directed ring edge, its offset form and K edge (if any).
  void run(const std::vector<PI>& outer, const std::vector<std::vector<PI>>& holes) {
    auto ss = CGAL::create_interior_straight_skeleton_2(outer.begin(), outer.end(), holes.begin(),
                                                        holes.end(), KI());
    XSECT_CHECK(ss != nullptr, "CGAL straight skeleton construction failed");
    struct FaceRec {
      std::vector<Ss::Vertex_handle> vs;
      const EdgeInfo* info;
    };
    std::vector<FaceRec> recs;
    for (auto f = ss->faces_begin(); f != ss->faces_end(); ++f) {
      Ss::Halfedge_handle h0 = f->halfedge();
      while (h0->is_bisector()) h0 = h0->next();
      const EdgeInfo& info = edges_[std::size_t(edge_of(h0))];
      if (!info.edge) continue;  // frame face: outside D by construction of the frame
      FaceRec rec{{}, &info};
      Ss::Halfedge_handle h = h0;
      do {
        rec.vs.push_back(h->vertex());
        h = h->next();
      } while (h != h0);
      recs.push_back(std::move(rec));
    }
    auto polygon = [&](const FaceRec& rec) {
      Ring2E poly;
      for (const auto& v : rec.vs) poly.push_back(exact_vertex(v));
      return poly;
    };
    // A face whose exact polygon is not simple and counterclockwise has an ill-conditioned
    // skeleton vertex: the exact common zero of its defining forms is far from the point
    // CGAL's combinatorics mean (nearly parallel edges whose rounded speeds differ,
    // docs/core-fronts.md). One vertex per round, the worst-conditioned one of such a face
    // not yet refitted (an exact minimum, no threshold), takes CGAL's point instead
    // (exact_vertex; once per vertex, so every face sharing it gets the identical point),
    // until every face passes or a failing face has no vertex left (emit_face then throws).
    // Each round refits one more vertex, so it ends.
    for (;;) {
      Ss::Vertex_handle worst;
      EK::FT worst_c;
      for (const FaceRec& rec : recs) {
        if (face_simple(polygon(rec))) continue;
        for (const auto& v : rec.vs) {
          if (v->is_contour() || refit_.count(v->id())) continue;
          const EK::FT c = conditioning(difference_rows(v));
          if (worst == Ss::Vertex_handle() || c < worst_c) worst = v, worst_c = c;
        }
      }
      if (worst == Ss::Vertex_handle()) break;
      refit_.insert(worst->id());
      vcache_.erase(worst->id());
    }
    for (const FaceRec& rec : recs) emit_face(polygon(rec), *rec.info);
  }

  /// Offset form of the skeleton contour edge p -> q (unknown space on its left, so a grows
  /// to the left): a(x) = s·λ_c·cross(q_c, x - p) for the direction class c of q - p.
  /// Exactly parallel edges (either orientation) share one class: one representative
  /// direction d_c and one rounded λ_c = 1/|d_c|, so their forms have the *same* gradient up
  /// to sign and their fronts the same speed, as CGAL's unit-speed fronts do. Without this,
  /// collinear or parallel edges of different lengths (every pixel staircase has many) get
  /// speeds differing by ~1e-16, and a skeleton vertex where CGAL meets four or more such
  /// fronts at one point has no exact common zero (the InternalError below). Axis-parallel
  /// classes get d_c = a unit axis vector and λ_c = 1, i.e. speed exactly 1. The form still
  /// vanishes exactly on the edge's line (d_c is exactly parallel to q - p).
  ExactAffine2 offset_form(const Point2E& p, const Point2E& q) {
    // The doubles from the lazy differences, as always: λ_c below is rounded from them and
    // is part of the exact forms.
    const double ddx = CGAL::to_double(q.x() - p.x()), ddy = CGAL::to_double(q.y() - p.y());
    const EK::Point_2 &P = CGAL::exact(p), &Q = CGAL::exact(q);
    const EK::FT dx = Q.x() - P.x(), dy = Q.y() - P.y();
    XSECT_CHECK(!CGAL::is_zero(dx) || !CGAL::is_zero(dy), "zero-length skeleton contour edge");
    const Direction* cls = nullptr;
    for (const Direction& c : classes_) {
      // cheap double filter (generous: exactly parallel directions pass it), then exact
      const double cr = ddx * c.ddy - ddy * c.ddx;
      if (std::abs(cr) > 1e-6 * std::hypot(ddx, ddy) * std::hypot(c.ddx, c.ddy)) continue;
      if (CGAL::is_zero(EK::FT(dx * c.dy - dy * c.dx))) {
        cls = &c;
        break;
      }
    }
    if (!cls) {
      Direction c;
      if (CGAL::is_zero(dx) || CGAL::is_zero(dy)) {
        c.dx = int(CGAL::sign(dx)), c.dy = int(CGAL::sign(dy)), c.lam = 1;
        c.ddx = double(CGAL::sign(dx)), c.ddy = double(CGAL::sign(dy));
      } else {
        c.dx = dx, c.dy = dy;
        c.lam = EK::FT(1.0 / std::hypot(ddx, ddy));  // normalised once in double (DESIGN §3)
        c.ddx = ddx, c.ddy = ddy;
      }
      classes_.push_back(c);
      cls = &classes_.back();
    }
    // s = +1 if q - p points along d_c, else -1
    const EK::FT l = CGAL::is_positive(EK::FT(dx * cls->dx + dy * cls->dy)) ? cls->lam : EK::FT(-cls->lam);
    // a(x) = l·(d_c.x·(y - p.y) - d_c.y·(x - p.x)): zero on the line, grows to the left of p -> q
    return {-l * cls->dy, l * cls->dx, l * (cls->dy * P.x() - cls->dx * P.y())};
  }

  void add_edge(const Point2E& p, const Point2E& q, const ExactAffine2& a, const StraightEdge* e) {
    edge_index_[edge_key(dbl(p), dbl(q))] = int(edges_.size());
    edges_.push_back({a, a.lazy(), e});
    exact_[dbl(p)] = p;
    exact_[dbl(q)] = q;
  }

 private:
  template <class H>
  int edge_of(H h) const {
    const auto a = std::make_pair(h->vertex()->point().x(), h->vertex()->point().y());
    const auto b = std::make_pair(h->opposite()->vertex()->point().x(),
                                  h->opposite()->vertex()->point().y());
    const auto it = edge_index_.find(edge_key(a, b));
    XSECT_CHECK(it != edge_index_.end(), "skeleton contour edge not among the input edges");
    return it->second;
  }

  /// The distinct input edges defining skeleton vertex v (at least 3).
  std::vector<int> defining_edges(Ss::Vertex_handle v) const {
    std::vector<int> def;
    auto c = v->defining_contour_halfedges_begin(), done = c;
    do {
      const int e = edge_of(*c);
      if (std::find(def.begin(), def.end(), e) == def.end()) def.push_back(e);
    } while (++c != done);
    XSECT_CHECK(def.size() >= 3, "skeleton vertex with fewer than 3 defining edges");
    return def;
  }

  /// The differences a_i - a_j of the forms of v's defining edges, i < j.
  std::vector<ExactAffine2> difference_rows(Ss::Vertex_handle v) const {
    const std::vector<int> def = defining_edges(v);
    std::vector<ExactAffine2> rows;
    for (std::size_t i = 0; i < def.size(); ++i)
      for (std::size_t j = i + 1; j < def.size(); ++j) {
        const ExactAffine2& ai = edges_[std::size_t(def[i])].ea;
        const ExactAffine2& aj = edges_[std::size_t(def[j])].ea;
        rows.push_back({ai.a - aj.a, ai.b - aj.b, ai.c - aj.c});
      }
    return rows;
  }

  /// How well the vertex is fixed by its forms: the largest squared sine of the angle between
  /// two bisector lines a_i - a_j = 0, exact (0 when all are parallel). A degree-3 vertex of
  /// two nearly parallel edges has all its bisectors nearly parallel.
  static EK::FT conditioning(const std::vector<ExactAffine2>& rows) {
    EK::FT best(0);
    for (std::size_t i = 0; i < rows.size(); ++i)
      for (std::size_t j = i + 1; j < rows.size(); ++j) {
        const ExactAffine2 &r1 = rows[i], &r2 = rows[j];
        const EK::FT n = (r1.a * r1.a + r1.b * r1.b) * (r2.a * r2.a + r2.b * r2.b);
        if (CGAL::is_zero(n)) continue;
        const EK::FT det = r1.a * r2.b - r2.a * r1.b;
        const EK::FT c = det * det / n;
        if (c > best) best = c;
      }
    return best;
  }

  Point2E exact_vertex(Ss::Vertex_handle v) {
    const auto it = vcache_.find(v->id());
    if (it != vcache_.end()) return it->second;
    Point2E p;
    if (v->is_contour()) {
      const auto c = exact_.find({v->point().x(), v->point().y()});
      XSECT_CHECK(c != exact_.end(), "skeleton contour vertex not an input vertex");
      p = c->second;
    } else {
      const double x = v->point().x(), y = v->point().y();
      if (refit_.count(v->id())) {
        // CGAL's own point, made exact. Its defining forms agree there only up to rounding,
        // so `a` may jump by a rounding-sized amount across the skeleton edges of this
        // vertex; the faces still share this one exact point and tile the unknown space
        // (checked by face_simple), and each piece carries its own edge's exact form (the
        // min-diagram over pieces decides where they compete). Deliberately not a point on
        // one bisector a_i = a_j: when all defining edges are nearly parallel (seen: three
        // nearly collinear K edges) every bisector's direction is rounding noise.
        p = Point2E(x, y);
        vcache_[v->id()] = p;
        return p;
      }
      const std::vector<ExactAffine2> rows = difference_rows(v);
      // Common zero of the differences: pick the first independent pair (collinear edges
      // give identical forms, so not only pairs with def[0]).
      std::optional<EK::Point_2> e;
      for (std::size_t i = 0; i < rows.size() && !e; ++i)
        for (std::size_t j = i + 1; j < rows.size() && !e; ++j) {
          const ExactAffine2 &r1 = rows[i], &r2 = rows[j];
          const EK::FT det = r1.a * r2.b - r2.a * r1.b;
          if (CGAL::is_zero(det)) continue;
          e = EK::Point_2((r1.b * r2.c - r2.b * r1.c) / det, (r2.a * r1.c - r1.a * r2.c) / det);
        }
      if (!e) {
        // All defining lines parallel: a collision of parallel fronts (e.g. collinear edges
        // merged into one front meeting an opposite front). The offsets fix the vertex only
        // up to a line, along which every defining a is equal; keep CGAL's position along it,
        // made exact and put exactly on the line.
        for (const ExactAffine2& r : rows)
          if (!CGAL::is_zero(r.a) || !CGAL::is_zero(r.b)) {
            e = on_line(r, x, y);
            break;
          }
        // else all forms identical: any point keeps a continuous
        if (!e) e = EK::Point_2(x, y);
      }
      const std::vector<int> def = defining_edges(v);
      const EK::FT t = edges_[std::size_t(def[0])].ea(*e);
      for (int d : def)
        XSECT_CHECK(edges_[std::size_t(d)].ea(*e) == t,
                    "degenerate skeleton vertex: exact offset forms disagree (a vertex of "
                    "degree > 3 whose edges have unequal rounded speeds)");
      p = leaf(*e);
    }
    vcache_[v->id()] = p;
    return p;
  }

  /// The point of the line r = 0 (r not constant) at CGAL's (x, y), moved along the axis the
  /// line is least parallel to, so that it lies exactly on the line.
  static EK::Point_2 on_line(const ExactAffine2& r, double x, double y) {
    const EK::FT ex(x), ey(y);
    if (CGAL::abs(r.b) >= CGAL::abs(r.a)) return EK::Point_2(ex, -(r.a * ex + r.c) / r.b);
    return EK::Point_2(-(r.b * ey + r.c) / r.a, ey);
  }

  /// The face polygon without repeated consecutive vertices (a skeleton vertex can coincide
  /// exactly with its neighbour).
  static Ring2E without_repeats(const Ring2E& poly) {
    Ring2E r;
    for (const Point2E& p : poly)
      if (r.empty() || r.back() != p) r.push_back(p);
    while (r.size() > 1 && r.front() == r.back()) r.pop_back();
    return r;
  }

  /// Exact check that a face polygon is simple and counterclockwise, as CGAL's face
  /// traversal gives it (CGAL's sweep on the exact points). If every face of one skeleton is,
  /// the faces tile its polygon: their boundary chains add up to the polygon's, so the
  /// winding numbers (each 0 or 1) add up to 1 inside it. Degenerate faces, which emit_face
  /// drops, pass.
  static bool face_simple(const Ring2E& poly) {
    const Ring2E r = without_repeats(poly);
    if (r.size() < 3) return true;
    CGAL::Polygon_2<K> P(r.begin(), r.end());
    const CGAL::Sign area = CGAL::sign(P.area());
    return area == CGAL::ZERO || (area == CGAL::POSITIVE && P.is_simple());
  }

  void emit_face(const Ring2E& face, const EdgeInfo& info) {
    const Ring2E poly = without_repeats(face);
    // Skeleton faces are simple (monotone along their edge); decompose into convex parts.
    using PT = CGAL::Partition_traits_2<K>;
    PT::Polygon_2 P(poly.begin(), poly.end());
    // sign(), not is_zero(): CGAL's is_zero of a lazy number always evaluates it exactly.
    if (P.size() < 3 || CGAL::sign(P.area()) == CGAL::ZERO) return;
    if (!face_simple(poly))
      throw InternalError("internal error: section '" + section_ +
                          "': an exterior straight-skeleton face is not simple and "
                          "counterclockwise after exact recomputation of its vertices (" +
                          std::to_string(P.size()) + " vertices)");
    std::vector<PT::Polygon_2> parts;
    CGAL::approx_convex_partition_2(P.vertices_begin(), P.vertices_end(), std::back_inserter(parts), PT());
    if (domain_sides_.empty())
      for (std::size_t i = 0, n = domain_.size(); i < n; ++i) {
        const EK::Point_2 &a = CGAL::exact(domain_[i]), &b = CGAL::exact(domain_[(i + 1) % n]);
        const EK::FT dx = b.x() - a.x(), dy = b.y() - a.y();
        domain_sides_.push_back({dy, -dx, dx * a.y() - dy * a.x()});
      }
    for (const auto& part : parts) {
      Ring2E r(part.vertices_begin(), part.vertices_end());
      r = normalize_convex(r);
      for (std::size_t i = 0; i < domain_sides_.size() && !r.empty(); ++i) r = clip_convex(r, domain_sides_[i]);
      if (r.empty()) continue;
      if (faces_) faces_->push_back({r, 0, info.a});
      auto strips = cut_into_strips(r, *info.edge, info.a);
      out_.insert(out_.end(), std::make_move_iterator(strips.begin()), std::make_move_iterator(strips.end()));
    }
  }

  const std::string& section_;
  const Ring2E& domain_;
  std::vector<LabelledConvex2>& out_;
  std::vector<LabelledConvex2>* faces_;
  std::vector<EdgeInfo> edges_;
  std::map<Key, int> edge_index_;
  std::map<std::pair<double, double>, Point2E> exact_;
  std::map<int, Point2E> vcache_;
  std::vector<ExactAffine2> domain_sides_;  ///< { f <= 0 } = left of each D edge
  std::set<int> refit_;  ///< skeleton vertices placed at CGAL's point
  struct Direction {
    EK::FT dx, dy, lam;
    double ddx = 0, ddy = 0;
  };
  std::deque<Direction> classes_;  ///< deque: offset_form keeps a pointer while appending
};

std::vector<PI> reversed_corners(const std::vector<StraightEdge>& edges) {
  std::vector<PI> r;
  for (auto it = edges.rbegin(); it != edges.rend(); ++it) {
    const auto q = dbl(it->q);
    r.emplace_back(q.first, q.second);
  }
  return r;
}

}  // namespace

std::vector<LabelledConvex2> extend_image_skeleton(const sections::Section& sec,
                                                   const std::vector<KnownPolygonRuns>& boundaries,
                                                   const Ring2E& domain,
                                                   std::vector<LabelledConvex2>* faces) {
  std::vector<LabelledConvex2> out;
  // Edges of every K ring, merged straight.
  std::vector<std::vector<StraightEdge>> outer(boundaries.size());
  std::vector<std::vector<std::vector<StraightEdge>>> holes(boundaries.size());
  double lo[2] = {1e300, 1e300}, hi[2] = {-1e300, -1e300};
  auto grow = [&](const Point2E& p) {
    const auto d = dbl(p);
    lo[0] = std::min(lo[0], d.first), lo[1] = std::min(lo[1], d.second);
    hi[0] = std::max(hi[0], d.first), hi[1] = std::max(hi[1], d.second);
  };
  for (const auto& p : domain) grow(p);
  for (std::size_t k = 0; k < boundaries.size(); ++k) {
    outer[k] = straight_edges(boundaries[k].outer);
    for (const auto& e : outer[k]) grow(e.p);
    for (const auto& h : boundaries[k].holes) holes[k].push_back(straight_edges(h));
  }
  auto add_ring_edges = [](Builder& b, const std::vector<StraightEdge>& ring) {
    for (const auto& e : ring) b.add_edge(e.q, e.p, b.offset_form(e.q, e.p), &e);
  };

  // 1. Outside all outer rings: a frame far enough that its fronts do not reach D before
  //    the K fronts (CGAL's outer frame margin for the largest offset needed).
  {
    const double diam = std::hypot(hi[0] - lo[0], hi[1] - lo[1]);
    double margin = diam;
    for (const auto& ring : outer) {
      std::vector<PI> pts;
      for (const auto& e : ring) pts.emplace_back(dbl(e.p).first, dbl(e.p).second);
      const auto m = CGAL::compute_outer_frame_margin(pts.begin(), pts.end(), 2 * diam);
      XSECT_CHECK(m.has_value(), "no outer frame margin");
      margin = std::max(margin, *m);
    }
    const double x0 = lo[0] - 2 * margin, y0 = lo[1] - 2 * margin;
    const double x1 = hi[0] + 2 * margin, y1 = hi[1] + 2 * margin;
    const Ring2E frame{{x0, y0}, {x1, y0}, {x1, y1}, {x0, y1}};
    Builder b(sec.id, domain, out, faces);
    std::vector<PI> fr;
    for (std::size_t i = 0; i < 4; ++i) {
      const Point2E &p = frame[i], &q = frame[(i + 1) % 4];
      // frame edge as a skeleton contour p -> q (CCW); its offset grows inwards (left)
      b.add_edge(p, q, b.offset_form(p, q), nullptr);
      fr.emplace_back(dbl(p).first, dbl(p).second);
    }
    std::vector<std::vector<PI>> hs;
    for (const auto& ring : outer) {
      add_ring_edges(b, ring);
      hs.push_back(reversed_corners(ring));
    }
    b.run(fr, hs);
  }
  // 2. Inside every hole of K, minus the K polygons nested in it.
  for (std::size_t k = 0; k < boundaries.size(); ++k)
    for (const auto& hole : holes[k]) {
      Builder b(sec.id, domain, out, faces);
      add_ring_edges(b, hole);
      auto inside_ring = [](const std::vector<StraightEdge>& ring, const Point2E& p) {
        Ring2E r;
        for (const auto& e : ring) r.push_back(e.p);
        return CGAL::bounded_side_2(r.begin(), r.end(), p, K()) == CGAL::ON_BOUNDED_SIDE;
      };
      std::vector<std::size_t> islands;
      for (std::size_t j = 0; j < boundaries.size(); ++j)
        if (j != k && !outer[j].empty() && inside_ring(hole, outer[j][0].p)) islands.push_back(j);
      std::vector<std::vector<PI>> hs;
      for (std::size_t j : islands) {
        // only islands directly inside this hole, not inside a hole of another island
        bool nested = false;
        for (std::size_t i : islands)
          for (const auto& ih : holes[i])
            if (i != j && inside_ring(ih, outer[j][0].p)) nested = true;
        if (nested) continue;
        add_ring_edges(b, outer[j]);
        hs.push_back(reversed_corners(outer[j]));
      }
      b.run(reversed_corners(hole), hs);
    }
  return out;
}

}  // namespace xsect::core::internal
