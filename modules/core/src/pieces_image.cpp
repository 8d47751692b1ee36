// The labelled image on the known region of a section, as convex labelled polygons
// (DESIGN §3 step 1, inside K). One CGAL-heavy TU: constrained Delaunay triangulation.
#include <CGAL/Constrained_Delaunay_triangulation_2.h>
#include <CGAL/Constrained_triangulation_plus_2.h>
#include <CGAL/Polygon_2_algorithms.h>
#include <CGAL/Triangulation_face_base_with_info_2.h>

#include <array>
#include <map>
#include <string>

#include "internal/pieces_2d.h"
#include "xsect/common/errors.h"

namespace xsect::core::internal {
namespace {

struct FaceInfo {
  int comp = -1;
  bool in_k = false, in_d = false;
  sections::Label label = 0;
  int poly = -1;
};

using Vb = CGAL::Triangulation_vertex_base_2<K>;
using Fbi = CGAL::Triangulation_face_base_with_info_2<FaceInfo, K>;
using Fb = CGAL::Constrained_triangulation_face_base_2<K, Fbi>;
using Tds = CGAL::Triangulation_data_structure_2<Vb, Fb>;
using Cdt0 = CGAL::Constrained_Delaunay_triangulation_2<K, Tds, CGAL::Exact_intersections_tag>;
using Cdt = CGAL::Constrained_triangulation_plus_2<Cdt0>;
using VH = Cdt::Vertex_handle;
using FH = Cdt::Face_handle;

Ring2E to_exact(const Ring2& r) {
  Ring2E out;
  out.reserve(r.size());
  for (const Point2& p : r) out.emplace_back(p.x, p.y);
  return out;
}

/// Orients a simple ring (the sections are validated: simple rings). CGAL's orientation_2
/// decides at the lexicographically smallest vertex, one exact predicate: no sum over the
/// ring (a lazy-number sum is an expression chain as long as the ring).
void orient(Ring2E& r, bool ccw) {
  const CGAL::Orientation s = CGAL::orientation_2(r.begin(), r.end(), K());
  if ((ccw && s == CGAL::CLOCKWISE) || (!ccw && s == CGAL::COUNTERCLOCKWISE)) std::reverse(r.begin(), r.end());
}

struct PolyE {
  Ring2E outer;
  std::vector<Ring2E> holes;
};

bool strictly_inside(const Ring2E& r, const Point2E& p) {
  return CGAL::bounded_side_2(r.begin(), r.end(), p, K()) == CGAL::ON_BOUNDED_SIDE;
}
bool inside(const PolyE& P, const Point2E& p) {
  if (!strictly_inside(P.outer, p)) return false;
  for (const auto& h : P.holes)
    if (strictly_inside(h, p)) return false;
  return true;
}

PolyE to_exact(const Polygon2WithHoles& p) {
  PolyE e{to_exact(p.outer), {}};
  orient(e.outer, true);
  for (const auto& h : p.holes) {
    e.holes.push_back(to_exact(h));
    orient(e.holes.back(), false);
  }
  return e;
}

/// The corner prev -> p -> next is convex (left turn) or straight (collinear, going on).
bool is_convex_corner(const Point2E& prev, const Point2E& p, const Point2E& next) {
  const auto o = CGAL::orientation(prev, p, next);
  if (o == CGAL::LEFT_TURN) return true;
  if (o == CGAL::RIGHT_TURN) return false;
  return CGAL::angle(prev, p, next) == CGAL::OBTUSE;
}

std::size_t find_edge(const std::vector<VH>& poly, VH a, VH b) {
  const std::size_t n = poly.size();
  for (std::size_t i = 0; i < n; ++i)
    if (poly[i] == a && poly[(i + 1) % n] == b) return i;
  XSECT_CHECK(false, "Hertel-Mehlhorn: polygon edge not found");
  return 0;
}

}  // namespace

Ring2E normalize_convex(const Ring2E& poly) {
  Ring2E r;
  for (const auto& p : poly)
    if (r.empty() || r.back() != p) r.push_back(p);
  while (r.size() > 1 && r.front() == r.back()) r.pop_back();
  bool changed = true;
  while (changed && r.size() >= 3) {
    changed = false;
    for (std::size_t i = 0; i < r.size() && r.size() >= 3; ++i) {
      const std::size_t n = r.size();
      if (CGAL::collinear(r[(i + n - 1) % n], r[i], r[(i + 1) % n])) {
        r.erase(r.begin() + long(i));
        changed = true;
        break;
      }
    }
  }
  if (r.size() < 3) return {};
  return r;
}

Ring2E clip_convex(const Ring2E& poly, const ExactAffine2& f) {
  const std::size_t n = poly.size();
  if (n < 3) return {};
  // Signs on lazy values (interval filter first), from leaf coefficients.
  const Affine2 lf = f.lazy();
  std::vector<CGAL::Sign> sg(n);
  bool any_out = false, any_in = false;
  for (std::size_t i = 0; i < n; ++i) {
    sg[i] = CGAL::sign(lf(poly[i]));
    if (sg[i] == CGAL::POSITIVE) any_out = true;
    if (sg[i] == CGAL::NEGATIVE) any_in = true;
  }
  if (!any_out) return poly;
  if (!any_in) return {};
  // f in integers (any nonzero multiple gives the same crossings), made on the first crossing.
  std::array<mpz_class, 3> F;
  bool have_f = false;
  Ring2E out;
  for (std::size_t i = 0; i < n; ++i) {
    const std::size_t j = (i + 1) % n;
    const auto si = sg[i], sj = sg[j];
    if (si != CGAL::POSITIVE) out.push_back(poly[i]);
    if ((si == CGAL::NEGATIVE && sj == CGAL::POSITIVE) ||
        (si == CGAL::POSITIVE && sj == CGAL::NEGATIVE)) {
      // The crossing p + lam (q - p), lam = f(p) / (f(p) - f(q)), on exact values, as a
      // leaf: homogeneously f(P) Q - f(Q) P for the integer points P, Q and integer f, then
      // reduced once per coordinate (the same rational point).
      if (!have_f) {
        const mpq_class* c[3] = {&f.a, &f.b, &f.c};
        mpz_class l = 1;
        for (const mpq_class* x : c) mpz_lcm(l.get_mpz_t(), l.get_mpz_t(), x->get_den_mpz_t());
        for (std::size_t k = 0; k < 3; ++k) F[k] = c[k]->get_num() * (l / c[k]->get_den());
        have_f = true;
      }
      const Hom2 P = homogeneous(CGAL::exact(poly[i])), Q = homogeneous(CGAL::exact(poly[j]));
      const mpz_class fp = F[0] * P.x + F[1] * P.y + F[2] * P.w, fq = F[0] * Q.x + F[1] * Q.y + F[2] * Q.w;
      mpq_class x(mpz_class(fp * Q.x - fq * P.x), mpz_class(fp * Q.w - fq * P.w));
      mpq_class y(mpz_class(fp * Q.y - fq * P.y), x.get_den());
      x.canonicalize();
      y.canonicalize();
      out.push_back(leaf(EK::Point_2(x, y)));
    }
  }
  return normalize_convex(out);
}

KnownImage2 label_known_region(const sections::Section& sec, const Ring2E& domain) {
  const bool full = !sec.known.has_value();
  std::vector<PolyE> known;
  if (full) {
    known.push_back({domain, {}});
  } else {
    for (const auto& k : *sec.known) known.push_back(to_exact(k));
  }
  std::vector<PolyE> regions;
  regions.reserve(sec.regions.size());
  for (const auto& r : sec.regions) regions.push_back(to_exact(r.shape));

  Cdt cdt;
  std::vector<std::vector<Cdt::Constraint_id>> known_ids(known.size());
  auto insert_ring = [&](const Ring2E& r) {
    return cdt.insert_constraint(r.begin(), r.end(), /*close=*/true);
  };
  insert_ring(domain);
  for (std::size_t i = 0; i < known.size(); ++i) {
    if (full) break;
    known_ids[i].push_back(insert_ring(known[i].outer));
    for (const auto& h : known[i].holes) known_ids[i].push_back(insert_ring(h));
  }
  for (const auto& r : regions) {
    insert_ring(r.outer);
    for (const auto& h : r.holes) insert_ring(h);
  }

  // Components of faces connected through unconstrained edges; one representative point each.
  // `with_regions`: also the label of each component (and the overlap check).
  auto classify = [&](Cdt& cdt, bool with_regions) {
    int ncomp = 0;
    std::vector<FH> stack;
    for (FH f : cdt.finite_face_handles()) {
      if (f->info().comp >= 0) continue;
      const int c = ncomp++;
      f->info().comp = c;
      stack.push_back(f);
      const Point2E rep = CGAL::centroid(f->vertex(0)->point(), f->vertex(1)->point(),
                                         f->vertex(2)->point());
      FaceInfo proto;
      proto.comp = c;
      proto.in_d = strictly_inside(domain, rep);
      for (const auto& k : known)
        if (inside(k, rep)) proto.in_k = true;
      if (proto.in_k && with_regions) {
        int found = -1;
        for (std::size_t r = 0; r < regions.size(); ++r) {
          if (!inside(regions[r], rep)) continue;
          if (found >= 0)
            throw InputError("", sec.id, "regions",
                             "regions " + std::to_string(found) + " and " + std::to_string(r) +
                                 " overlap",
                             "regions of one section must not overlap; adjacent regions share edges");
          found = int(r);
        }
        proto.label = found >= 0 ? sec.regions[std::size_t(found)].label : 0;
      }
      while (!stack.empty()) {
        FH g = stack.back();
        stack.pop_back();
        g->info() = proto;
        for (int i = 0; i < 3; ++i) {
          FH nb = g->neighbor(i);
          if (cdt.is_infinite(nb) || nb->info().comp >= 0 || cdt.is_constrained({g, i})) continue;
          nb->info().comp = c;
          stack.push_back(nb);
        }
      }
    }
  };
  classify(cdt, true);

  // Hertel–Mehlhorn: merge kept triangles (of the same label if `by_label`) while the
  // union stays convex.
  auto merge_convex = [&](Cdt& cdt, bool by_label) {
    auto kept = [&](FH f) { return !cdt.is_infinite(f) && f->info().in_k && f->info().in_d; };
    std::vector<std::vector<VH>> polys;
    std::vector<int> parent;
    for (FH f : cdt.finite_face_handles()) {
      if (!kept(f)) continue;
      f->info().poly = int(polys.size());
      polys.push_back({f->vertex(0), f->vertex(1), f->vertex(2)});
      parent.push_back(int(parent.size()));
    }
    auto find = [&](int x) {
      while (parent[std::size_t(x)] != x) x = parent[std::size_t(x)] = parent[std::size_t(parent[std::size_t(x)])];
      return x;
    };
    // Each edge between two kept faces once, in the faces' container order, from the face
    // numbered first. Not cdt.finite_edges(): it reports an edge from the face of lower
    // *address*, so the greedy merge order (hence the polygons and their order) depended on
    // the heap layout of the process (measured: the same input by a relative or an absolute
    // path gave different images and a different triangle order in the output).
    for (FH f : cdt.finite_face_handles())
      for (int i = 0; i < 3; ++i) {
        FH g = f->neighbor(i);
        if (!kept(f) || !kept(g) || g->info().poly < f->info().poly) continue;
        if (by_label && f->info().label != g->info().label) continue;
        const int A = find(f->info().poly), B = find(g->info().poly);
        if (A == B) continue;
        VH a = f->vertex(Cdt::ccw(i)), b = f->vertex(Cdt::cw(i));
        auto& PA = polys[std::size_t(A)];
        auto& PB = polys[std::size_t(B)];
        const std::size_t na = PA.size(), nb = PB.size();
        const std::size_t ia = find_edge(PA, a, b), ib = find_edge(PB, b, a);
        const VH a_prev = PA[(ia + na - 1) % na], a_next = PB[(ib + 2) % nb];
        const VH b_prev = PB[(ib + nb - 1) % nb], b_next = PA[(ia + 2) % na];
        if (!is_convex_corner(a_prev->point(), a->point(), a_next->point()) ||
            !is_convex_corner(b_prev->point(), b->point(), b_next->point()))
          continue;
        std::vector<VH> merged;
        merged.reserve(na + nb - 2);
        for (std::size_t k = 0; k < na; ++k) merged.push_back(PA[(ia + 1 + k) % na]);  // b .. a
        for (std::size_t k = 2; k < nb; ++k) merged.push_back(PB[(ib + k) % nb]);      // after a .. before b
        PA = std::move(merged);
        PB.clear();
        parent[std::size_t(B)] = A;
      }
    std::vector<std::pair<Ring2E, sections::Label>> res;
    for (FH f : cdt.finite_face_handles()) {
      if (!kept(f)) continue;
      const int p = f->info().poly;
      if (find(p) != p || polys[std::size_t(p)].empty()) continue;
      Ring2E r;
      for (VH v : polys[std::size_t(p)]) r.push_back(v->point());
      r = normalize_convex(r);
      XSECT_CHECK(!r.empty(), "degenerate convex image part");
      res.emplace_back(std::move(r), f->info().label);
    }
    return res;
  };

  KnownImage2 out;
  for (auto& [r, l] : merge_convex(cdt, true)) out.inside.push_back({std::move(r), l, std::nullopt});
  // Convex parts of K ∩ D alone (for the front pieces, which ignore labels): from a
  // triangulation of D and K's rings only, so the parts do not follow the region vertices
  // inside K (fan phantom frames: ~19 parts of the image's triangulation, 3–6 of K's own).
  if (full) {
    out.known_parts.push_back(domain);
  } else {
    Cdt kcdt;
    kcdt.insert_constraint(domain.begin(), domain.end(), /*close=*/true);
    for (const auto& k : known) {
      kcdt.insert_constraint(k.outer.begin(), k.outer.end(), /*close=*/true);
      for (const auto& h : k.holes) kcdt.insert_constraint(h.begin(), h.end(), /*close=*/true);
    }
    classify(kcdt, false);
    for (auto& rl : merge_convex(kcdt, false)) out.known_parts.push_back(std::move(rl.first));
  }

  // Labels along the boundary of K (partial sections), from the face left of each sub-edge.
  if (!full) {
    for (std::size_t k = 0; k < known.size(); ++k) {
      KnownPolygonRuns pr;
      for (std::size_t c = 0; c < known_ids[k].size(); ++c) {
        std::vector<BoundaryRun> runs;
        VH prev;
        bool first = true;
        for (VH v : cdt.vertices_in_constraint(known_ids[k][c])) {
          if (!first && v != prev) {
            FH f;
            int i;
            const bool ok = cdt.is_edge(prev, v, f, i);
            XSECT_CHECK(ok, "constraint sub-edge missing from the triangulation");
            if (f->vertex(Cdt::ccw(i)) != prev) f = f->neighbor(i);
            XSECT_CHECK(!cdt.is_infinite(f) && f->info().in_k, "known side of a K edge not in K");
            runs.push_back({prev->point(), v->point(), f->info().label});
          }
          prev = v;
          first = false;
        }
        if (c == 0)
          pr.outer = std::move(runs);
        else
          pr.holes.push_back(std::move(runs));
      }
      out.boundaries.push_back(std::move(pr));
    }
  }
  return out;
}

}  // namespace xsect::core::internal
