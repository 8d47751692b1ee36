// Exact convex polyhedra and their clipping by planes (internal/polyhedron_convex.h).
#include <CGAL/intersections.h>
#include <gmpxx.h>

#include <algorithm>
#include <type_traits>
#include <unordered_map>

#include "internal/polyhedron_convex.h"
#include "xsect/common/errors.h"

namespace xsect::core::internal {

OrientedPlane PlaneTable::intern(const K::Plane_3& p) {
  using EK = K::Exact_kernel;
  static_assert(std::is_same_v<EFT, mpq_class>, "the exact kernel's FT is expected to be mpq_class");
  const EK::Plane_3& e = CGAL::exact(p);
  const EFT c[4] = {e.a(), e.b(), e.c(), e.d()};
  int lead = -1;
  for (int i = 0; i < 3 && lead < 0; ++i)
    if (!CGAL::is_zero(c[i])) lead = i;
  XSECT_CHECK(lead >= 0, "degenerate plane (zero normal)");
  // Canonical form: the primitive integer coefficient vector with a positive leading
  // coefficient. Integer coefficients spare later exact work (three-plane vertices, side
  // tests) much of the rational normalisation (gcds) of the exact fallbacks.
  mpz_class l = 1, g = 0;
  for (const EFT& x : c) mpz_lcm(l.get_mpz_t(), l.get_mpz_t(), x.get_den_mpz_t());
  std::array<EFT, 4> key;
  for (int i = 0; i < 4; ++i) {
    const mpz_class n = c[i].get_num() * (l / c[i].get_den());
    mpz_gcd(g.get_mpz_t(), g.get_mpz_t(), n.get_mpz_t());
    key[std::size_t(i)] = n;
  }
  if (CGAL::is_negative(c[lead])) g = -g;
  for (EFT& x : key) x = EFT(mpz_class(x.get_num() / g));
  const bool flip = CGAL::is_negative(c[lead]);
  auto it = index_.find(key);
  if (it != index_.end()) return {it->second, flip};
  const int id = static_cast<int>(planes_.size());
  // Lazy leaves from the exact values (K::Plane_3::Rep = Lazy: one node, exact known).
  const EK::Plane_3 canon(key[0], key[1], key[2], key[3]);
  planes_.emplace_back(K::Plane_3::Rep(canon));
  opposite_.emplace_back(K::Plane_3::Rep(canon.opposite()));
  index_.emplace(std::move(key), id);
  return {id, flip};
}

void ConvexPolyhedron::update_bbox() {
  XSECT_CHECK(!vertices.empty(), "empty polyhedron");
  bbox = vertices[0].bbox();
  for (const auto& v : vertices) bbox += v.bbox();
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
  for (int f = 0; f < 6; ++f) {
    const int axis = f / 2;
    const bool is_max = f % 2;
    FT a[3] = {0, 0, 0};
    a[axis] = is_max ? 1 : -1;  // outward normal
    const FT d = is_max ? FT(-hi[axis]) : FT(lo[axis]);
    const OrientedPlane op = t.intern(K::Plane_3(a[0], a[1], a[2], d));
    if (face_planes) face_planes->push_back(op);
    p.faces.push_back({op, {loops[f][0], loops[f][1], loops[f][2], loops[f][3]}});
  }
  p.update_bbox();
  return p;
}

int face_side(const ConvexPolyhedron& p, OrientedPlane h) {
  for (const auto& f : p.faces)
    if (f.plane.id == h.id) return f.plane.flip == h.flip ? -1 : 1;
  return 0;
}

int side_of(const ConvexPolyhedron& p, OrientedPlane h, const PlaneTable& t) {
  const int f = face_side(p, h);
  return f != 0 ? f : side_of(p, t.oriented(h));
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

// Builds the part of `p` made of `faces` (loops over the extended vertex array `all`) plus
// a cap on `cap_plane` closing the directed edges that lie on the cut plane.
ConvexPolyhedron assemble(const std::vector<K::Point_3>& all, std::vector<PolyFace>&& faces,
                          const std::vector<char>& on_plane, OrientedPlane cap_plane) {
  // Cap: the reversed on-plane edges of the part's loops form one cycle.
  std::unordered_map<int, int> next;
  int start = -1;
  for (const auto& f : faces) {
    const std::size_t n = f.loop.size();
    for (std::size_t k = 0; k < n; ++k) {
      const int a = f.loop[k], b = f.loop[(k + 1) % n];
      if (on_plane[a] && on_plane[b]) {
        XSECT_CHECK(next.emplace(b, a).second, "cap vertex with two successors");
        start = b;
      }
    }
  }
  XSECT_CHECK(next.size() >= 3, "clip cap with fewer than 3 edges");
  PolyFace cap{cap_plane, {}};
  int v = start;
  do {
    cap.loop.push_back(v);
    auto it = next.find(v);
    XSECT_CHECK(it != next.end(), "open clip cap");
    v = it->second;
    XSECT_CHECK(cap.loop.size() <= next.size(), "clip cap is not one cycle");
  } while (v != start);
  XSECT_CHECK(cap.loop.size() == next.size(), "clip cap is not one cycle");
  faces.push_back(std::move(cap));

  // Compact the vertices.
  ConvexPolyhedron out;
  std::unordered_map<int, int> remap;
  for (auto& f : faces)
    for (int& i : f.loop) {
      auto [it, fresh] = remap.emplace(i, static_cast<int>(out.vertices.size()));
      if (fresh) out.vertices.push_back(all[i]);
      i = it->second;
    }
  out.faces = std::move(faces);
  out.update_bbox();
  return out;
}

}  // namespace

ClipResult clip(const ConvexPolyhedron& p, OrientedPlane h, const PlaneTable& t) {
  ClipResult r;
  // A face of p on h's plane decides without any predicate (and without forcing exact
  // evaluation of the vertices on it, which a side test of a point on the plane would).
  if (const int f = face_side(p, h); f != 0) {
    (f < 0 ? r.inside : r.outside) = p;
    return r;
  }
  const K::Plane_3& H = t.oriented(h);
  const std::size_t nv = p.vertices.size();
  std::vector<signed char> s(nv);
  bool neg = false, pos = false;
  for (std::size_t i = 0; i < nv; ++i) {
    const CGAL::Oriented_side o = H.oriented_side(p.vertices[i]);
    s[i] = o == CGAL::ON_NEGATIVE_SIDE ? -1 : (o == CGAL::ON_POSITIVE_SIDE ? 1 : 0);
    neg |= s[i] < 0;
    pos |= s[i] > 0;
  }
  if (!pos) {
    r.inside = p;
    return r;
  }
  if (!neg) {
    r.outside = p;
    return r;
  }

  // Directed edge -> face, to find the second plane through a crossing edge.
  std::unordered_map<std::uint64_t, int> edge_face;
  edge_face.reserve(nv * 4);
  for (std::size_t fi = 0; fi < p.faces.size(); ++fi) {
    const auto& l = p.faces[fi].loop;
    for (std::size_t k = 0; k < l.size(); ++k)
      edge_face.emplace(edge_key(l[k], l[(k + 1) % l.size()]), static_cast<int>(fi));
  }
  std::vector<K::Point_3> all = p.vertices;
  std::vector<char> on_plane(nv);
  for (std::size_t i = 0; i < nv; ++i) on_plane[i] = s[i] == 0;
  std::unordered_map<std::uint64_t, int> cut_cache;
  auto cut = [&](int a, int b, int face) -> int {
    const std::uint64_t key = edge_key(std::min(a, b), std::max(a, b));
    auto it = cut_cache.find(key);
    if (it != cut_cache.end()) return it->second;
    auto g = edge_face.find(edge_key(b, a));
    XSECT_CHECK(g != edge_face.end(), "polyhedron edge without a twin");
    const auto x = CGAL::intersection(t.canonical(p.faces[face].plane.id),
                                      t.canonical(p.faces[g->second].plane.id), H);
    const K::Point_3* q = x ? boost::get<K::Point_3>(&*x) : nullptr;
    XSECT_CHECK(q, "crossing edge does not meet the cut plane in a point");
    const int id = static_cast<int>(all.size());
    all.push_back(*q);
    on_plane.push_back(1);
    cut_cache.emplace(key, id);
    return id;
  };

  std::vector<PolyFace> in_faces, out_faces;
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
      out_faces.push_back(f);
      continue;
    }
    PolyFace fin{f.plane, {}}, fout{f.plane, {}};
    const std::size_t n = f.loop.size();
    for (std::size_t k = 0; k < n; ++k) {
      const int a = f.loop[k], b = f.loop[(k + 1) % n];
      if (s[a] <= 0) fin.loop.push_back(a);
      if (s[a] >= 0) fout.loop.push_back(a);
      if (s[a] * s[b] < 0) {
        const int c = cut(a, b, static_cast<int>(fi));
        fin.loop.push_back(c);
        fout.loop.push_back(c);
      }
    }
    in_faces.push_back(std::move(fin));
    out_faces.push_back(std::move(fout));
  }
  r.inside = assemble(all, std::move(in_faces), on_plane, h);
  r.outside = assemble(all, std::move(out_faces), on_plane, {h.id, !h.flip});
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
