// Pixel-edge contour tracing (trace_label_image.h). No ITK, no CGAL: the graph lives on the
// half-pixel lattice in integers ("doubled" coordinates: lattice corner (a, b) is (2a, 2b),
// the midpoint of a pixel edge has one odd coordinate), so every predicate is exact int64.
#include "xsect/ingest/trace_label_image.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <limits>
#include <unordered_map>

#include "xsect/common/errors.h"
#include "xsect/common/union_find.h"

namespace xsect::ingest {
namespace {

using i64 = std::int64_t;
constexpr i64 kUnknown = std::numeric_limits<i64>::max();  // larger than every label

struct P {
  i64 x = 0, y = 0;
  friend bool operator==(const P& a, const P& b) { return a.x == b.x && a.y == b.y; }
  friend bool operator!=(const P& a, const P& b) { return !(a == b); }
};

i64 orient(const P& a, const P& b, const P& c) {
  const i64 d = (b.x - a.x) * (c.y - a.y) - (b.y - a.y) * (c.x - a.x);
  return (d > 0) - (d < 0);
}
bool on_segment(const P& a, const P& b, const P& p) {  // p collinear with a, b
  return std::min(a.x, b.x) <= p.x && p.x <= std::max(a.x, b.x) && std::min(a.y, b.y) <= p.y &&
         p.y <= std::max(a.y, b.y);
}
/// Closed segments [a,b] and [c,d] share at least one point.
bool segments_meet(const P& a, const P& b, const P& c, const P& d) {
  const i64 o1 = orient(a, b, c), o2 = orient(a, b, d), o3 = orient(c, d, a), o4 = orient(c, d, b);
  if (o1 * o2 < 0 && o3 * o4 < 0) return true;  // proper crossing
  return (o1 == 0 && on_segment(a, b, c)) || (o2 == 0 && on_segment(a, b, d)) ||
         (o3 == 0 && on_segment(c, d, a)) || (o4 == 0 && on_segment(c, d, b));
}

enum Dir { kN = 0, kE = 1, kS = 2, kW = 3 };
constexpr int kDx[4] = {0, 1, 0, -1};
constexpr int kDy[4] = {-1, 0, 1, 0};
int opposite(int d) { return (d + 2) & 3; }

enum Kind : std::uint8_t { kNone = 0, kPass = 2, kJunction = 3, kBridgeMain = 4, kBridgeAnti = 5 };

/// The whole graph for one image. Pixels are addressed on a grid padded by one unknown
/// pixel on every side, so pixel (c, r), -1 <= c <= W, -1 <= r <= H, is always valid.
struct Graph {
  int W, H;
  std::vector<i64> val;  // padded (W+2)*(H+2)

  std::size_t pix(int c, int r) const { return std::size_t(r + 1) * (W + 2) + (c + 1); }
  i64 v(int c, int r) const { return val[pix(c, r)]; }

  /// Edge present at corner (a, b) on side d.
  bool side(int a, int b, int d) const {
    switch (d) {
      case kN: return v(a - 1, b - 1) != v(a, b - 1);
      case kS: return v(a - 1, b) != v(a, b);
      case kW: return v(a - 1, b - 1) != v(a - 1, b);
      default: return v(a, b - 1) != v(a, b);
    }
  }
  Kind kind(int a, int b) const {
    const i64 tl = v(a - 1, b - 1), tr = v(a, b - 1), bl = v(a - 1, b), br = v(a, b);
    const int deg = (tl != tr) + (bl != br) + (tl != bl) + (tr != br);
    if (deg == 0) return kNone;
    XSECT_CHECK(deg != 1, "pixel-edge graph vertex of degree 1");
    if (deg == 2) return kPass;
    if (deg == 3) return kJunction;
    const bool main_eq = tl == br, anti_eq = tr == bl;
    if (!main_eq && !anti_eq) return kJunction;
    if (main_eq && anti_eq) return tl < tr ? kBridgeMain : kBridgeAnti;
    return main_eq ? kBridgeMain : kBridgeAnti;
  }
  /// Index of the unit edge leaving corner (a, b) on side d (vertical edges first).
  std::size_t edge(int a, int b, int d) const {
    const std::size_t nv = std::size_t(W + 1) * H;
    switch (d) {
      case kN: return std::size_t(b - 1) * (W + 1) + a;
      case kS: return std::size_t(b) * (W + 1) + a;
      case kW: return nv + std::size_t(b) * W + (a - 1);
      default: return nv + std::size_t(b) * W + a;
    }
  }
  std::size_t num_edges() const { return std::size_t(W + 1) * H + std::size_t(W) * (H + 1); }
  /// Left and right pixel of the edge leaving corner (a, b) in direction d, in (col,row)
  /// coordinates with "left" = direction rotated by +90 degrees.
  std::size_t left_pix(int a, int b, int d) const {
    switch (d) {
      case kN: return pix(a, b - 1);
      case kS: return pix(a - 1, b);
      case kE: return pix(a, b);
      default: return pix(a - 1, b - 1);
    }
  }
  std::size_t right_pix(int a, int b, int d) const {
    switch (d) {
      case kN: return pix(a - 1, b - 1);
      case kS: return pix(a, b);
      case kE: return pix(a, b - 1);
      default: return pix(a - 1, b);
    }
  }
};

P corner_pt(int a, int b) { return {2 * i64(a), 2 * i64(b)}; }
P mid_pt(int a, int b, int d) { return {2 * i64(a) + kDx[d], 2 * i64(b) + kDy[d]}; }
/// Side paired with `s` at a bridge corner.
int bridge_pair(Kind k, int s) {
  if (k == kBridgeMain) {  // TL-BR connected: N<->E, W<->S
    static constexpr int m[4] = {kE, kN, kW, kS};
    return m[s];
  }
  static constexpr int m[4] = {kW, kS, kE, kN};  // TR-BL connected: N<->W, E<->S
  return m[s];
}

/// Components of equal values: 4-neighbours plus bridged diagonals. Padded indices.
std::vector<std::int32_t> components(const Graph& g, bool known_only, std::size_t* nbridges) {
  const int PW = g.W + 2, PH = g.H + 2;
  UnionFind d(std::size_t(PW) * PH);
  auto same = [&](std::size_t a, std::size_t b) {
    return known_only ? (g.val[a] != kUnknown && g.val[b] != kUnknown) : g.val[a] == g.val[b];
  };
  for (int r = 0; r < PH; ++r)
    for (int c = 0; c < PW; ++c) {
      const std::size_t i = std::size_t(r) * PW + c;
      if (c + 1 < PW && same(i, i + 1)) d.unite(std::int32_t(i), std::int32_t(i + 1));
      if (r + 1 < PH && same(i, i + PW)) d.unite(std::int32_t(i), std::int32_t(i + PW));
    }
  std::size_t nb = 0;
  for (int b = 0; b <= g.H; ++b)
    for (int a = 0; a <= g.W; ++a) {
      const Kind k = g.kind(a, b);
      if (k == kBridgeMain || k == kBridgeAnti) {
        ++nb;
        const std::size_t p = k == kBridgeMain ? g.pix(a - 1, b - 1) : g.pix(a, b - 1);
        const std::size_t q = k == kBridgeMain ? g.pix(a, b) : g.pix(a - 1, b);
        if (known_only ? (g.val[p] != kUnknown && g.val[q] != kUnknown) : true)
          d.unite(std::int32_t(p), std::int32_t(q));
      }
    }
  if (nbridges) *nbridges = nb;
  std::vector<std::int32_t> comp(d.size());
  for (std::size_t i = 0; i < comp.size(); ++i) comp[i] = d.find(std::int32_t(i));
  return comp;
}

struct Chain {
  std::vector<P> pts;           // original lattice points; closed chains repeat pts[0] at end
  std::vector<char> keep;       // simplification: kept points
  std::size_t lpix = 0, rpix = 0;  // padded pixel left / right
  bool closed() const { return pts.front() == pts.back(); }
};

std::uint64_t pkey(const P& p) { return (std::uint64_t(p.y) << 32) | std::uint64_t(p.x); }

/// Douglas-Peucker between kept indices i < j (explicit stack), distance to the segment.
double seg_dist(const P& a, const P& b, const P& p) {
  const double dx = double(b.x - a.x), dy = double(b.y - a.y);
  const double px = double(p.x - a.x), py = double(p.y - a.y);
  const double L2 = dx * dx + dy * dy;
  double t = L2 > 0 ? (px * dx + py * dy) / L2 : 0.0;
  t = std::clamp(t, 0.0, 1.0);
  const double ex = px - t * dx, ey = py - t * dy;
  return std::sqrt(ex * ex + ey * ey);
}
std::size_t farthest(const std::vector<P>& pts, std::size_t i, std::size_t j, double* dist) {
  std::size_t best = i + 1;
  double bd = -1;
  for (std::size_t k = i + 1; k < j; ++k) {
    const double d = seg_dist(pts[i], pts[j], pts[k]);
    if (d > bd) bd = d, best = k;
  }
  if (dist) *dist = bd;
  return best;
}
void douglas_peucker(Chain& c, std::size_t i0, std::size_t j0, double tol) {
  std::vector<std::pair<std::size_t, std::size_t>> st{{i0, j0}};
  while (!st.empty()) {
    auto [i, j] = st.back();
    st.pop_back();
    if (j <= i + 1) continue;
    double d;
    const std::size_t k = farthest(c.pts, i, j, &d);
    if (d > tol) {
      c.keep[k] = 1;
      st.push_back({i, k});
      st.push_back({k, j});
    }
  }
}
void simplify_chain(Chain& c, double tol) {
  const std::size_t n = c.pts.size();
  c.keep.assign(n, 0);
  c.keep[0] = c.keep[n - 1] = 1;
  if (!c.closed()) {
    douglas_peucker(c, 0, n - 1, tol);
    return;
  }
  // Closed: anchor, the point farthest from it, then DP on both halves; at least 3 vertices.
  std::size_t m = 1;
  i64 bd = -1;
  for (std::size_t k = 1; k + 1 < n; ++k) {
    const i64 dx = c.pts[k].x - c.pts[0].x, dy = c.pts[k].y - c.pts[0].y;
    if (dx * dx + dy * dy > bd) bd = dx * dx + dy * dy, m = k;
  }
  c.keep[m] = 1;
  douglas_peucker(c, 0, m, tol);
  douglas_peucker(c, m, n - 1, tol);
  if (std::count(c.keep.begin(), c.keep.end(), 1) < 4) {
    double d1, d2;
    const std::size_t k1 = farthest(c.pts, 0, m, &d1), k2 = farthest(c.pts, m, n - 1, &d2);
    if (m > 1 && (d1 >= d2 || n - 1 - m < 2)) c.keep[k1] = 1;
    else c.keep[k2] = 1;
  }
}
/// Re-inserts the farthest original point of the shortcut starting at kept index i.
bool refine_from(Chain& c, std::size_t i) {
  std::size_t j = i + 1;
  while (!c.keep[j]) ++j;
  if (j == i + 1) return false;
  c.keep[farthest(c.pts, i, j, nullptr)] = 1;
  return true;
}

struct Seg {
  std::int32_t chain;
  std::int32_t i, j;  // kept indices into chain.pts
};

/// Integer point-in-ring, crossing number. Returns +1 inside, -1 outside, 0 on the ring.
int point_in_ring(const std::vector<P>& ring, const P& q) {
  bool in = false;
  for (std::size_t k = 0, n = ring.size(); k < n; ++k) {
    const P& a = ring[k];
    const P& b = ring[(k + 1) % n];
    if (orient(a, b, q) == 0 && on_segment(a, b, q)) return 0;
    if ((a.y > q.y) != (b.y > q.y)) {
      // x-coordinate of the crossing compared with q.x, exactly: sign of orient
      const i64 o = orient(a, b, q);
      if ((b.y > a.y) ? o > 0 : o < 0) in = !in;
    }
  }
  return in ? 1 : -1;
}
i64 area2(const std::vector<P>& r) {
  i64 s = 0;
  for (std::size_t k = 0, n = r.size(); k < n; ++k) {
    const P& a = r[k];
    const P& b = r[(k + 1) % n];
    s += a.x * b.y - b.x * a.y;
  }
  return s;
}

struct HalfChain {
  std::int32_t chain;
  bool fwd;
};

struct RingRef {
  std::vector<HalfChain> parts;
  std::int32_t comp;   // owning component (label or known component)
  i64 orig_area2 = 0;  // before simplification
};

}  // namespace

std::string describe(const MergedIsland& m) {
  char buf[320];
  std::snprintf(buf, sizeof buf,
                "island of label %d (%zu px, %.2f mm², centre at pixel (%.1f, %.1f), (u, v) = "
                "(%.3f, %.3f) mm) merged into label %d (min island %d px)",
                m.label, m.pixels, m.area_mm2, m.centre_col, m.centre_row, m.u_mm, m.v_mm, m.into,
                m.min_island_px);
  return buf;
}

TracedImage trace_label_image(const LabelImage2D& img, const PixelGrid2D& grid,
                              const TraceOptions& opt) {
  if (img.width <= 0 || img.height <= 0 ||
      img.labels.size() != std::size_t(img.width) * std::size_t(img.height))
    throw InputError("", std::nullopt, "labels", "label image is empty or its size does not match");
  if (!img.known.empty() && img.known.size() != img.labels.size())
    throw InputError("", std::nullopt, "mask", "mask size does not match the label image");
  if (img.width >= (1 << 28) || img.height >= (1 << 28))
    throw InputError("", std::nullopt, "labels", "label image too large (2^28 pixels per side)");
  if (!(opt.simplify_px >= 0) || !std::isfinite(opt.simplify_px))
    throw InputError("", std::nullopt, "simplify", "tolerance must be finite and >= 0");
  if (!std::isfinite(opt.simplify_known_px))
    throw InputError("", std::nullopt, "simplify-known", "tolerance must be finite");

  TracedImage out;
  Graph g{img.width, img.height, {}};
  const int W = g.W, H = g.H;
  g.val.assign(std::size_t(W + 2) * (H + 2), kUnknown);
  for (int r = 0; r < H; ++r)
    for (int c = 0; c < W; ++c) {
      const std::int32_t l = img.at(c, r);
      if (l < 0)
        throw InputError("", std::nullopt, "labels",
                         "negative label " + std::to_string(l) + " at pixel (" +
                             std::to_string(c) + ", " + std::to_string(r) + ")");
      if (img.is_known(c, r)) g.val[g.pix(c, r)] = l;
    }
  const double hx = 0.5 * grid.spacing_col_mm, hy = 0.5 * grid.spacing_row_mm;

  // 1. Islands: merge small label components into their best neighbour, and say so.
  std::vector<std::int32_t> comp = components(g, false, nullptr);
  if (opt.min_island_px > 1) {
    std::unordered_map<std::int32_t, std::size_t> size;
    for (std::size_t i = 0; i < comp.size(); ++i)
      if (g.val[i] != kUnknown) ++size[comp[i]];
    std::unordered_map<std::int32_t, std::unordered_map<i64, std::size_t>> nb;  // small comp -> label -> edges
    auto small = [&](std::int32_t c) { return size[c] < std::size_t(opt.min_island_px); };
    const int PW = W + 2;
    for (std::size_t i = 0; i < comp.size(); ++i) {
      if (g.val[i] == kUnknown) continue;
      for (std::size_t j : {i + 1, i + std::size_t(PW)}) {
        if (j >= comp.size() || g.val[j] == kUnknown || comp[i] == comp[j]) continue;
        if (small(comp[i])) ++nb[comp[i]][g.val[j]];
        if (small(comp[j])) ++nb[comp[j]][g.val[i]];
      }
    }
    std::unordered_map<std::int32_t, i64> target;
    for (auto& [c, m] : nb) {
      i64 best = kUnknown;
      std::size_t be = 0;
      for (auto& [l, e] : m)
        if (e > be || (e == be && l < best)) best = l, be = e;
      target[c] = best;
    }
    struct Acc { double sc = 0, sr = 0; std::size_t n = 0; i64 label = 0; };
    std::unordered_map<std::int32_t, Acc> acc;
    for (int r = 0; r < H; ++r)
      for (int c = 0; c < W; ++c) {
        const std::size_t i = g.pix(c, r);
        auto t = target.find(comp[i]);
        if (t == target.end()) continue;
        Acc& a = acc[comp[i]];
        a.sc += c, a.sr += r, ++a.n, a.label = g.val[i];
      }
    std::vector<std::int32_t> order;
    for (auto& [c, a] : acc) order.push_back(c);
    std::sort(order.begin(), order.end());
    for (std::int32_t c : order) {
      const Acc& a = acc[c];
      MergedIsland m;
      m.label = std::int32_t(a.label);
      m.into = target[c] == kUnknown ? -1 : std::int32_t(target[c]);
      m.pixels = a.n;
      m.area_mm2 = double(a.n) * grid.spacing_col_mm * grid.spacing_row_mm;
      m.centre_col = a.sc / double(a.n), m.centre_row = a.sr / double(a.n);
      m.u_mm = m.centre_col * grid.spacing_col_mm, m.v_mm = m.centre_row * grid.spacing_row_mm;
      m.min_island_px = opt.min_island_px;
      out.islands.push_back(m);
    }
    out.stats.islands_merged = order.size();
    for (std::size_t i = 0; i < comp.size() && !order.empty(); ++i) {
      auto t = target.find(comp[i]);
      if (t != target.end() && g.val[i] != kUnknown) g.val[i] = t->second;
    }
  }
  std::size_t nbridges = 0;
  comp = components(g, false, &nbridges);
  const std::vector<std::int32_t> kcomp = components(g, true, nullptr);
  out.stats.bridges = nbridges;
  const std::int32_t frame_comp = comp[0];  // padded pixel (-1, -1): the unbounded outside

  // 2. Corner kinds and chains.
  std::vector<std::uint8_t> kinds(std::size_t(W + 1) * (H + 1));
  for (int b = 0; b <= H; ++b)
    for (int a = 0; a <= W; ++a) {
      const Kind k = g.kind(a, b);
      kinds[std::size_t(b) * (W + 1) + a] = k;
      if (k == kJunction) ++out.stats.junctions;
    }
  auto kind_at = [&](int a, int b) { return Kind(kinds[std::size_t(b) * (W + 1) + a]); };
  std::vector<char> visited(g.num_edges(), 0);
  std::vector<Chain> chains;

  // Walks from corner (a, b) along side d; returns false when it came back to a visited edge.
  auto walk = [&](int a, int b, int d, Chain& ch, bool from_junction) {
    ch.lpix = g.left_pix(a, b, d);
    ch.rpix = g.right_pix(a, b, d);
    if (from_junction) ch.pts.push_back(corner_pt(a, b));
    for (;;) {
      visited[g.edge(a, b, d)] = 1;
      a += kDx[d], b += kDy[d];
      const int s = opposite(d);
      const Kind k = kind_at(a, b);
      if (k == kJunction) {
        XSECT_CHECK(from_junction, "closed loop reached a junction");
        ch.pts.push_back(corner_pt(a, b));
        return;
      }
      int nd = -1;
      if (k == kPass) {
        ch.pts.push_back(corner_pt(a, b));
        for (int t = 0; t < 4; ++t)
          if (t != s && g.side(a, b, t)) nd = t;
      } else {
        XSECT_CHECK(k == kBridgeMain || k == kBridgeAnti, "chain through an empty corner");
        nd = bridge_pair(k, s);
        ch.pts.push_back(mid_pt(a, b, s));
        ch.pts.push_back(mid_pt(a, b, nd));
      }
      XSECT_CHECK(nd >= 0 && g.side(a, b, nd), "chain has no way on");
      if (visited[g.edge(a, b, nd)]) {
        XSECT_CHECK(!from_junction, "open chain ran into a visited edge");
        return;
      }
      d = nd;
    }
  };
  for (int b = 0; b <= H; ++b)
    for (int a = 0; a <= W; ++a) {
      if (kind_at(a, b) != kJunction) continue;
      for (int d = 0; d < 4; ++d)
        if (g.side(a, b, d) && !visited[g.edge(a, b, d)]) {
          Chain ch;
          walk(a, b, d, ch, true);
          chains.push_back(std::move(ch));
        }
    }
  // Closed loops without junction: vertical edges downwards, horizontal edges eastwards.
  for (int b = 0; b <= H; ++b)
    for (int a = 0; a <= W; ++a)
      for (int d : {kS, kE}) {
        if ((d == kS && b == H) || (d == kE && a == W)) continue;
        if (!g.side(a, b, d) || visited[g.edge(a, b, d)]) continue;
        Chain ch;
        walk(a, b, d, ch, false);
        // Anchor: the smallest point in (y, x) order; close the loop on it.
        auto it = std::min_element(ch.pts.begin(), ch.pts.end(), [](const P& p, const P& q) {
          return p.y != q.y ? p.y < q.y : p.x < q.x;
        });
        std::rotate(ch.pts.begin(), it, ch.pts.end());
        ch.pts.push_back(ch.pts.front());
        chains.push_back(std::move(ch));
      }
  out.stats.chains = chains.size();
  if (chains.empty()) return out;  // everything unknown

  // 3. Rings from half-chains: per component, and for the known region.
  std::unordered_map<std::uint64_t, std::vector<std::pair<std::int32_t, HalfChain>>> out_at;
  std::unordered_map<std::uint64_t, HalfChain> out_known_at;
  auto hstart = [&](HalfChain h) -> const P& {
    return h.fwd ? chains[h.chain].pts.front() : chains[h.chain].pts.back();
  };
  auto hend = [&](HalfChain h) -> const P& {
    return h.fwd ? chains[h.chain].pts.back() : chains[h.chain].pts.front();
  };
  auto hleft = [&](HalfChain h) { return h.fwd ? chains[h.chain].lpix : chains[h.chain].rpix; };
  auto hright = [&](HalfChain h) { return h.fwd ? chains[h.chain].rpix : chains[h.chain].lpix; };
  auto is_known_boundary = [&](HalfChain h) {
    return g.val[hleft(h)] != kUnknown && g.val[hright(h)] == kUnknown;
  };
  for (std::int32_t k = 0; k < std::int32_t(chains.size()); ++k)
    for (bool f : {true, false}) {
      const HalfChain h{k, f};
      auto& v = out_at[pkey(hstart(h))];
      for (auto& e : v) XSECT_CHECK(e.first != comp[hleft(h)], "component twice at a vertex");
      v.push_back({comp[hleft(h)], h});
      if (is_known_boundary(h)) {
        XSECT_CHECK(!out_known_at.count(pkey(hstart(h))), "known boundary twice at a vertex");
        out_known_at[pkey(hstart(h))] = h;
      }
    }
  std::vector<RingRef> rings, known_rings;
  {
    std::vector<char> used(2 * chains.size(), 0), kused(2 * chains.size(), 0);
    auto hid = [](HalfChain h) { return std::size_t(h.chain) * 2 + (h.fwd ? 0 : 1); };
    for (std::int32_t k = 0; k < std::int32_t(chains.size()); ++k)
      for (bool f : {true, false}) {
        const HalfChain h0{k, f};
        if (!used[hid(h0)]) {
          RingRef r;
          r.comp = comp[hleft(h0)];
          HalfChain h = h0;
          do {
            used[hid(h)] = 1;
            r.parts.push_back(h);
            HalfChain next{-1, true};
            for (auto& e : out_at[pkey(hend(h))])
              if (e.first == r.comp) next = e.second;
            XSECT_CHECK(next.chain >= 0, "ring does not close");
            h = next;
          } while (!(h.chain == h0.chain && h.fwd == h0.fwd));
          rings.push_back(std::move(r));
        }
        if (is_known_boundary(h0) && !kused[hid(h0)]) {
          RingRef r;
          r.comp = kcomp[hleft(h0)];
          HalfChain h = h0;
          do {
            kused[hid(h)] = 1;
            r.parts.push_back(h);
            auto it = out_known_at.find(pkey(hend(h)));
            XSECT_CHECK(it != out_known_at.end(), "known ring does not close");
            h = it->second;
          } while (!(h.chain == h0.chain && h.fwd == h0.fwd));
          known_rings.push_back(std::move(r));
        }
      }
  }

  // Ring geometry from the current simplification.
  auto ring_pts = [&](const RingRef& r, bool all_points) {
    std::vector<P> pts;
    for (const HalfChain& h : r.parts) {
      const Chain& c = chains[h.chain];
      const std::size_t n = c.pts.size();
      for (std::size_t t = 0; t + 1 < n; ++t) {
        const std::size_t i = h.fwd ? t : n - 1 - t;
        if (all_points || c.keep[i]) pts.push_back(c.pts[i]);
      }
    }
    return pts;
  };
  for (Chain& c : chains) c.keep.assign(c.pts.size(), 1);
  for (auto* rs : {&rings, &known_rings})
    for (RingRef& r : *rs) r.orig_area2 = area2(ring_pts(r, true));

  // Polygons: per component, the outer ring (positive area) and holes (negative).
  struct Poly {
    std::int32_t outer = -1;
    std::vector<std::int32_t> holes;
  };
  auto group = [&](const std::vector<RingRef>& rs, bool with_frame) {
    std::unordered_map<std::int32_t, Poly> polys;
    for (std::int32_t i = 0; i < std::int32_t(rs.size()); ++i) {
      Poly& p = polys[rs[i].comp];
      XSECT_CHECK(rs[i].orig_area2 != 0, "ring of zero area");
      if (rs[i].orig_area2 > 0) {
        XSECT_CHECK(p.outer < 0, "component with two outer rings");
        p.outer = i;
      } else {
        p.holes.push_back(i);
      }
    }
    for (auto& [c, p] : polys)
      XSECT_CHECK(p.outer >= 0 || (with_frame && c == frame_comp), "component without outer ring");
    return polys;
  };
  const auto polys = group(rings, true);
  const auto kpolys = group(known_rings, false);

  // 4. Simplify once per chain; refine until the subdivision keeps its topology.
  std::size_t npts = 0;
  for (const Chain& c : chains) npts += c.pts.size() - 1;
  out.stats.corner_points = npts;
  const double tol = 2.0 * opt.simplify_px;
  const double tol_known = opt.simplify_known_px >= 0 ? 2.0 * opt.simplify_known_px : 2.0 * tol;
  for (Chain& c : chains) {
    const bool known_edge = g.val[c.lpix] == kUnknown || g.val[c.rpix] == kUnknown;
    const double t = known_edge ? tol_known : tol;
    if (t > 0) simplify_chain(c, t);
  }
  for (int round = 0;; ++round) {
    XSECT_CHECK(round < 1000000, "simplification refinement does not converge");
    // (a) No two segments meet except where the graph says they do.
    std::vector<Seg> segs;
    for (std::int32_t k = 0; k < std::int32_t(chains.size()); ++k) {
      const Chain& c = chains[k];
      std::int32_t i = 0;
      for (std::int32_t j = 1; j < std::int32_t(c.pts.size()); ++j)
        if (c.keep[j]) segs.push_back({k, i, j}), i = j;
    }
    constexpr i64 kCell = 16;
    std::unordered_map<std::uint64_t, std::vector<std::int32_t>> cells;
    auto cell_key = [](i64 cx, i64 cy) { return (std::uint64_t(cy) << 32) | std::uint64_t(cx); };
    for (std::int32_t s = 0; s < std::int32_t(segs.size()); ++s) {
      const P& a = chains[segs[s].chain].pts[segs[s].i];
      const P& b = chains[segs[s].chain].pts[segs[s].j];
      for (i64 cy = std::min(a.y, b.y) / kCell; cy <= std::max(a.y, b.y) / kCell; ++cy)
        for (i64 cx = std::min(a.x, b.x) / kCell; cx <= std::max(a.x, b.x) / kCell; ++cx)
          cells[cell_key(cx, cy)].push_back(s);
    }
    std::vector<char> bad(segs.size(), 0);
    bool any_bad = false;
    for (auto& [key, list] : cells) {
      const i64 cx = i64(key & 0xffffffffu), cy = i64(key >> 32);
      for (std::size_t x = 0; x < list.size(); ++x)
        for (std::size_t y = x + 1; y < list.size(); ++y) {
          const Seg& s = segs[list[x]];
          const Seg& t = segs[list[y]];
          const P& a = chains[s.chain].pts[s.i];
          const P& b = chains[s.chain].pts[s.j];
          const P& c = chains[t.chain].pts[t.i];
          const P& d = chains[t.chain].pts[t.j];
          // Test each pair once: in the cell holding the low corner of the bbox overlap.
          const i64 ox = std::max(std::min(a.x, b.x), std::min(c.x, d.x));
          const i64 oy = std::max(std::min(a.y, b.y), std::min(c.y, d.y));
          if (ox / kCell != cx || oy / kCell != cy) continue;
          const int shared = (a == c) + (a == d) + (b == c) + (b == d);
          bool violation;
          if (shared == 0) {
            violation = segments_meet(a, b, c, d);
          } else if (shared == 1) {
            const P& q = (a == c || a == d) ? a : b;
            const P& p1 = q == a ? b : a;
            const P& p2 = q == c ? d : c;
            violation = orient(p1, q, p2) == 0 &&
                        (p1.x - q.x) * (p2.x - q.x) + (p1.y - q.y) * (p2.y - q.y) > 0;
          } else {
            violation = true;
          }
          if (violation) bad[list[x]] = bad[list[y]] = 1, any_bad = true;
        }
    }
    if (any_bad) {
      bool refined = false;
      for (std::size_t s = 0; s < segs.size(); ++s)
        if (bad[s] && refine_from(chains[segs[s].chain], std::size_t(segs[s].i))) refined = true;
      XSECT_CHECK(refined, "original pixel-edge chains cross");
      out.stats.refinements += std::count(bad.begin(), bad.end(), 1);
      continue;
    }
    // (b) Orientation kept, holes inside their outer ring and not inside each other.
    std::vector<std::int32_t> bad_rings, bad_krings;
    auto check = [&](const std::vector<RingRef>& rs,
                     const std::unordered_map<std::int32_t, Poly>& ps,
                     std::vector<std::int32_t>& bads) {
      std::vector<std::vector<P>> geo(rs.size());
      for (std::size_t i = 0; i < rs.size(); ++i) {
        geo[i] = ring_pts(rs[i], false);
        const i64 a = area2(geo[i]);
        if ((a > 0) != (rs[i].orig_area2 > 0) || a == 0) bads.push_back(std::int32_t(i));
      }
      if (!bads.empty()) return;
      struct Box { i64 x0, y0, x1, y1; };
      std::vector<Box> box(rs.size());
      for (std::size_t i = 0; i < rs.size(); ++i) {
        Box b{geo[i][0].x, geo[i][0].y, geo[i][0].x, geo[i][0].y};
        for (const P& q : geo[i])
          b.x0 = std::min(b.x0, q.x), b.y0 = std::min(b.y0, q.y), b.x1 = std::max(b.x1, q.x),
          b.y1 = std::max(b.y1, q.y);
        box[i] = b;
      }
      auto in_box = [&](std::int32_t r, const P& q) {
        return box[r].x0 <= q.x && q.x <= box[r].x1 && box[r].y0 <= q.y && q.y <= box[r].y1;
      };
      for (const auto& [c, p] : ps) {
        for (std::size_t x = 0; x < p.holes.size(); ++x) {
          const std::int32_t h = p.holes[x];
          const P& q = geo[h][0];
          if (p.outer >= 0 && (!in_box(p.outer, q) || point_in_ring(geo[p.outer], q) != 1))
            bads.push_back(h), bads.push_back(p.outer);
          for (std::size_t y = 0; y < p.holes.size(); ++y)
            if (x != y && in_box(p.holes[y], q) && point_in_ring(geo[p.holes[y]], q) != -1)
              bads.push_back(h), bads.push_back(p.holes[y]);
        }
      }
    };
    check(rings, polys, bad_rings);
    check(known_rings, kpolys, bad_krings);
    if (bad_rings.empty() && bad_krings.empty()) break;
    bool refined = false;
    auto refine_ring = [&](const RingRef& r) {
      for (const HalfChain& h : r.parts) {
        Chain& c = chains[h.chain];
        std::vector<std::size_t> starts;
        for (std::size_t i = 0; i + 1 < c.pts.size(); ++i)
          if (c.keep[i]) starts.push_back(i);
        for (std::size_t i : starts)
          if (refine_from(c, i)) refined = true, ++out.stats.refinements;
      }
    };
    for (std::int32_t i : bad_rings) refine_ring(rings[i]);
    for (std::int32_t i : bad_krings) refine_ring(known_rings[i]);
    XSECT_CHECK(refined, "original pixel-edge rings are not nested correctly");
  }
  std::size_t kept = 0;
  for (const Chain& c : chains) kept += std::count(c.keep.begin(), c.keep.end() - 1, 1);
  out.stats.kept_points = kept;

  // 5. Output in (u, v) mm, polygons in the order of their component (raster order).
  auto to_mm = [&](const std::vector<P>& pts) {
    Ring2 r;
    r.reserve(pts.size());
    for (const P& p : pts) r.push_back({double(p.x - 1) * hx, double(p.y - 1) * hy});
    return r;
  };
  auto emit = [&](const std::vector<RingRef>& rs, const Poly& p) {
    Polygon2WithHoles poly;
    poly.outer = to_mm(ring_pts(rs[p.outer], false));
    std::vector<std::int32_t> hs = p.holes;
    std::sort(hs.begin(), hs.end());
    for (std::int32_t h : hs) poly.holes.push_back(to_mm(ring_pts(rs[h], false)));
    return poly;
  };
  std::vector<std::int32_t> ids;
  for (const auto& [c, p] : kpolys) ids.push_back(c);
  std::sort(ids.begin(), ids.end());
  for (std::int32_t c : ids) out.known.push_back(emit(known_rings, kpolys.at(c)));
  ids.clear();
  for (const auto& [c, p] : polys)
    if (c != frame_comp && g.val[c] != kUnknown && g.val[c] != 0) ids.push_back(c);
  std::sort(ids.begin(), ids.end());
  for (std::int32_t c : ids)
    out.regions.push_back({sections::Label(g.val[c]), emit(rings, polys.at(c))});
  return out;
}

}  // namespace xsect::ingest
