// Agreement of intersecting sections along their common line (crossings.h). Doubles only:
// a report. Written here rather than with CGAL's arrangements: a line against polygon
// rings is a handful of parameter intersections and even-odd tests per section pair.
#include "xsect/sections/crossings.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <utility>

namespace xsect::sections {
namespace {

struct Line2 {
  Point2 p, d;  ///< p + t d, d of unit length
};

// Parameters t where the line crosses the ring's edges.
void ring_crossings(const Ring2& r, const Line2& l, std::vector<double>& ts) {
  const std::size_t n = r.size();
  for (std::size_t i = 0; i < n; ++i) {
    const Point2& a = r[i];
    const Point2& b = r[(i + 1) % n];
    // Signed distances of a and b from the line (normal (-d.y, d.x)).
    const double sa = -(a.x - l.p.x) * l.d.y + (a.y - l.p.y) * l.d.x;
    const double sb = -(b.x - l.p.x) * l.d.y + (b.y - l.p.y) * l.d.x;
    if ((sa > 0) == (sb > 0) && sa != 0 && sb != 0) continue;
    if (sa == sb) {  // edge on the line: both ends are breakpoints
      ts.push_back((a.x - l.p.x) * l.d.x + (a.y - l.p.y) * l.d.y);
      ts.push_back((b.x - l.p.x) * l.d.x + (b.y - l.p.y) * l.d.y);
      continue;
    }
    const double f = sa / (sa - sb);
    const Point2 q{a.x + f * (b.x - a.x), a.y + f * (b.y - a.y)};
    ts.push_back((q.x - l.p.x) * l.d.x + (q.y - l.p.y) * l.d.y);
  }
}

bool in_ring(const Ring2& r, const Point2& q) {  // even-odd
  bool in = false;
  for (std::size_t i = 0, n = r.size(); i < n; ++i) {
    const Point2& a = r[i];
    const Point2& b = r[(i + 1) % n];
    if ((a.y > q.y) != (b.y > q.y) && q.x < a.x + (q.y - a.y) * (b.x - a.x) / (b.y - a.y)) in = !in;
  }
  return in;
}

bool in_polygon(const Polygon2WithHoles& p, const Point2& q) {
  if (!in_ring(p.outer, q)) return false;
  for (const Ring2& h : p.holes)
    if (in_ring(h, q)) return false;
  return true;
}

void polygon_crossings(const Polygon2WithHoles& p, const Line2& l, std::vector<double>& ts) {
  ring_crossings(p.outer, l, ts);
  for (const Ring2& h : p.holes) ring_crossings(h, l, ts);
}

// The line in section s's coordinates.
Line2 in_plane(const Section& s, const Point3& p0, const Vector3& d) {
  const Point3 r = p0 - s.origin;
  Line2 l{{dot(r, s.u), dot(r, s.v)}, {dot(d, s.u), dot(d, s.v)}};
  const double len = std::hypot(l.d.x, l.d.y);  // 1 up to rounding (d lies in the plane)
  l.d = {l.d.x / len, l.d.y / len};
  return l;
}

}  // namespace

CrossingReport crossing_agreement(const SectionSet& s, std::size_t keep) {
  CrossingReport rep;
  const std::size_t S = s.sections.size();
  std::vector<CrossingPair> all;
  std::vector<double> ts;
  for (std::size_t a = 0; a < S; ++a)
    for (std::size_t b = a + 1; b < S; ++b) {
      const Section& A = s.sections[a];
      const Section& B = s.sections[b];
      const Vector3 na = A.unit_normal(), nb = B.unit_normal();
      const Vector3 dd = cross(na, nb);
      const double dl = norm(dd);
      if (!(dl > 1e-9)) continue;  // parallel (or numerically so): no common line
      const Vector3 d = (1.0 / dl) * dd;
      // The point of the line nearest the origin of A: x = alpha na + beta nb.
      const double ca = dot(na, A.origin), cb = dot(nb, B.origin), k = dot(na, nb);
      const double den = 1 - k * k;
      const Point3 p0 = ((ca - cb * k) / den) * na + ((cb - ca * k) / den) * nb;
      const Line2 la = in_plane(A, p0, d), lb = in_plane(B, p0, d);
      // Breakpoints: every ring crossing of either section (the two parametrisations share
      // t up to rounding: both measure from p0 along d).
      ts.clear();
      for (const auto& [sec, l] : {std::pair<const Section*, const Line2*>{&A, &la}, {&B, &lb}}) {
        if (sec->known)
          for (const auto& p : *sec->known) polygon_crossings(p, *l, ts);
        for (const auto& r : sec->regions) polygon_crossings(r.shape, *l, ts);
      }
      if (ts.size() < 2) continue;
      std::sort(ts.begin(), ts.end());
      CrossingPair cp{a, b, 0, 0, 0};
      double stretch = 0;
      auto label_at = [](const Section& sec, const Line2& l, double t, bool& known) {
        const Point2 q{l.p.x + t * l.d.x, l.p.y + t * l.d.y};
        known = !sec.known;
        if (sec.known)
          for (const auto& p : *sec.known)
            if (in_polygon(p, q)) known = true;
        if (!known) return Label(0);
        for (const auto& r : sec.regions)
          if (in_polygon(r.shape, q)) return r.label;
        return Label(0);
      };
      for (std::size_t i = 0; i + 1 < ts.size(); ++i) {
        const double len = ts[i + 1] - ts[i];
        if (!(len > 0)) continue;
        const double m = 0.5 * (ts[i] + ts[i + 1]);
        bool ka = false, kb = false;
        const Label xa = label_at(A, la, m, ka), xb = label_at(B, lb, m, kb);
        if (!ka || !kb) {
          stretch = 0;
          continue;
        }
        cp.shared_mm += len;
        if (xa != xb) {
          cp.disagree_mm += len;
          stretch += len;
          cp.longest_mm = std::max(cp.longest_mm, stretch);
        } else {
          stretch = 0;
        }
      }
      if (!(cp.shared_mm > 0)) continue;
      ++rep.pairs;
      rep.shared_mm += cp.shared_mm;
      if (cp.disagree_mm > 0) {
        ++rep.pairs_disagreeing;
        rep.disagree_mm += cp.disagree_mm;
        rep.longest_mm = std::max(rep.longest_mm, cp.longest_mm);
        all.push_back(cp);
      }
    }
  std::sort(all.begin(), all.end(), [](const CrossingPair& x, const CrossingPair& y) {
    return x.disagree_mm > y.disagree_mm || (x.disagree_mm == y.disagree_mm && (x.a < y.a || (x.a == y.a && x.b < y.b)));
  });
  if (all.size() > keep) all.resize(keep);
  rep.worst = std::move(all);
  return rep;
}

std::string crossing_note(const CrossingReport& r, const SectionSet& s) {
  if (r.pairs_disagreeing == 0 || r.worst.empty()) return {};
  const CrossingPair& w = r.worst.front();
  char buf[768];
  std::snprintf(buf, sizeof buf,
                "%zu of %zu pairs of crossing sections disagree along their common line, over %.3g mm of "
                "%.3g mm in all (most: '%s' and '%s', %.3g mm; longest stretch %.3g mm): the surface "
                "interpolates both and is pinched there (docs/sections.md, Crossing sections)",
                r.pairs_disagreeing, r.pairs, r.disagree_mm, r.shared_mm, s.sections[w.a].id.c_str(),
                s.sections[w.b].id.c_str(), w.disagree_mm, r.longest_mm);
  return buf;
}

}  // namespace xsect::sections
