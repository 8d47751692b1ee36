// Merging adjacent same-owner, same-label convex cells (internal/cell_merge.h).
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <map>
#include <optional>
#include <unordered_map>
#include <tuple>

#include "internal/cell_merge.h"
#include "internal/diagram_parallel.h"
#include "xsect/common/errors.h"

namespace xsect::core::internal {
namespace {

/// For each vertex position i of face f's loop: the plane ids of the faces across its
/// incoming edge (in[i]) and its outgoing edge (out[i]); -1 where f has no twin edge (not a
/// closed polyhedron). One pass over the loops, no map: the cells have ~10 faces.
struct Corners {
  std::vector<int> in, out;
};
void corners(const ConvexPolyhedron& p, int f, Corners& c) {
  const auto& lf = p.faces[std::size_t(f)].loop;
  const std::size_t n = lf.size();
  thread_local std::vector<int> pos;
  pos.assign(p.vertices.size(), -1);
  for (std::size_t i = 0; i < n; ++i) pos[std::size_t(lf[i])] = int(i);
  c.in.assign(n, -1);
  c.out.assign(n, -1);
  for (std::size_t g = 0; g < p.faces.size(); ++g) {
    if (int(g) == f) continue;
    const auto& lg = p.faces[g].loop;
    for (std::size_t k = 0; k < lg.size(); ++k) {
      const int x = lg[k], y = lg[(k + 1) % lg.size()];
      // g's edge x -> y is the twin of f's edge y -> x.
      const int py = pos[std::size_t(y)], px = pos[std::size_t(x)];
      if (py < 0 || px < 0 || lf[(std::size_t(py) + 1) % n] != x) continue;
      c.out[std::size_t(py)] = p.faces[g].plane.id;
      c.in[std::size_t(px)] = p.faces[g].plane.id;
    }
  }
}

/// Every vertex of `b` is on the closed inner side of every face plane of `a` except face
/// `fa`. A face of b on the plane decides by ids; else one vertex_sides call per plane (one
/// rounding-mode switch; a vertex on one of its defining planes costs nothing, so the
/// vertices b shares with a's faces are free unless the union creases there).
bool inside_other_planes(const ConvexPolyhedron& a, int fa, const ConvexPolyhedron& b, const PlaneTable& t) {
  thread_local std::vector<signed char> sides;
  for (std::size_t g = 0; g < a.faces.size(); ++g) {
    if (int(g) == fa) continue;
    const OrientedPlane h = a.faces[g].plane;
    const int fs = face_side(b, h);  // b has a face on this plane: decided by ids
    if (fs < 0) continue;
    if (fs > 0) return false;
    if (vertex_sides(b.vertices, b.vplanes, h, t, sides).second) return false;
  }
  return true;
}

struct FaceEntry {
  int plane;
  std::uint64_t owner;  ///< owner key (owner_key)
  std::int32_t label;
  bool flip;
  int cell, face, nverts;
  CGAL::Bbox_3 bbox;  ///< of the vertices' intervals: (min of inf, max of sup) per axis
  /// Per axis, the largest lower end and the smallest upper end of the vertices'
  /// intervals: the exact minimum coordinate of the face lies in [bbox.min, min_sup], the
  /// exact maximum in [max_inf, bbox.max].
  double min_sup[3], max_inf[3];
};

/// Can the two faces be the same polygon? Then their exact vertex sets, hence their exact
/// minimum and maximum coordinates, are equal, so the intervals holding them must meet.
/// An exact filter on the stored intervals (no tolerance): a pair it rejects has faces that
/// differ, which union_is_convex rejects (it holds only for one common polygon). Most
/// candidates with overlapping face boxes are faces that merely overlap (fan phantom: ~90%
/// of the pairs tested failed).
bool may_be_same_polygon(const FaceEntry& x, const FaceEntry& y) {
  for (int d = 0; d < 3; ++d)
    if (x.bbox.min(d) > y.min_sup[d] || y.bbox.min(d) > x.min_sup[d] || x.max_inf[d] > y.bbox.max(d) ||
        y.max_inf[d] > x.bbox.max(d))
      return false;
  return true;
}

struct Pair {
  int a, fa, b, fb;  // a < b (cell indices)
};

std::uint64_t mix(std::uint64_t h, std::uint64_t x) {  // splitmix64 step over h ^ x
  std::uint64_t z = h ^ (x + 0x9e3779b97f4a7c15ULL);
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}

/// Cells merge only with the same owners: the owner piece, or for an envelope cell its
/// owner set and known label (diagram_build.h). The key is the owner itself for a plain
/// cell, else a hash of the set with the top bit set. Equal owners give equal keys; an
/// equal key of two envelope cells is confirmed by same_owners (a hash may collide).
std::uint64_t owner_key(const DiagramCell& c) {
  if (c.co_owners.empty()) return std::uint64_t(std::uint32_t(c.owner));
  std::uint64_t h = mix(std::uint64_t(std::uint32_t(c.owner)), std::uint64_t(std::uint32_t(c.uniform)));
  for (int g : c.co_owners) h = mix(h, std::uint64_t(std::uint32_t(g)));
  return h | (std::uint64_t(1) << 63);
}

bool same_owners(const DiagramCell& a, const DiagramCell& b) {
  return a.owner == b.owner && a.co_owners == b.co_owners && (a.co_owners.empty() || a.uniform == b.uniform);
}

/// A set of 64-bit hash keys as a bitmap (one bit per key, by its low bits): no false
/// negatives, a few false positives. Used only as a filter before the exact group
/// comparison, where a false positive merely adds an index entry that pairs with nothing new.
class KeyFilter {
 public:
  /// Empties the filter for `expected` keys (the storage is kept across calls: a fresh
  /// allocation of this size is an mmap whose pages fault in on every merge pass).
  void reset(std::size_t expected) {
    std::size_t bits = 64;
    while (bits < 64 * expected) bits *= 2;
    words_.assign(bits / 64, 0);
    mask_ = bits - 1;
  }
  void insert(std::uint64_t k) { words_[(k & mask_) >> 6] |= std::uint64_t(1) << (k & 63); }
  /// Safe from several threads at once (an atomic OR: the result is the same set).
  void insert_atomic(std::uint64_t k) {
    __atomic_fetch_or(&words_[(k & mask_) >> 6], std::uint64_t(1) << (k & 63), __ATOMIC_RELAXED);
  }
  bool has(std::uint64_t k) const { return words_[(k & mask_) >> 6] >> (k & 63) & 1; }

 private:
  std::vector<std::uint64_t> words_;
  std::uint64_t mask_ = 0;
};

/// Which cells can share a point with a cell not yet checked: a uniform n³ grid over the
/// domain marks the grid cells covered by the unchecked cells' bounding boxes (a difference
/// array, O(1) per box), and answers "does this box cover a marked grid cell?" in O(1)
/// (prefix sums). Two closed boxes that overlap share a point, whose grid cell is in both
/// index ranges (the index map x -> floor((x - lo) / size), clamped, is monotone in x), so a
/// cell that shares a face with an unchecked cell always passes: an exact filter, no
/// tolerance. Cost O(n³) per build.
class TouchGrid {
 public:
  void reset(const CGAL::Bbox_3& domain, int n) {
    n_ = n;
    sum_.assign(std::size_t(n + 1) * (n + 1) * (n + 1), 0);
    for (int d = 0; d < 3; ++d) {
      lo_[d] = domain.min(d);
      const double w = domain.max(d) - domain.min(d);
      inv_[d] = w > 0 ? n / w : 0;
    }
  }
  void mark(const CGAL::Bbox_3& b) {
    int a[3], c[3];
    range(b, a, c);
    for (int m = 0; m < 8; ++m) {  // corners of [a, c + 1) with alternating signs
      const int i = m & 1 ? c[0] + 1 : a[0], j = m & 2 ? c[1] + 1 : a[1], k = m & 4 ? c[2] + 1 : a[2];
      // Atomic: boxes are marked from several threads (sums commute: the same grid).
      __atomic_fetch_add(&at(i, j, k), (__builtin_popcount(unsigned(m)) & 1) ? -1 : 1, __ATOMIC_RELAXED);
    }
  }
  /// After the last mark: coverage -> marked (0/1) -> prefix sums over [0, i) x [0, j) x [0, k).
  void finish() {
    prefix();  // coverage at (i, j, k) for i, j, k < n
    for (int i = n_; i >= 0; --i)
      for (int j = n_; j >= 0; --j)
        for (int k = n_; k >= 0; --k) {
          const bool inside = i > 0 && j > 0 && k > 0;
          at(i, j, k) = inside && at(i - 1, j - 1, k - 1) > 0 ? 1 : 0;  // shifted by one
        }
    prefix();
  }
  bool touches(const CGAL::Bbox_3& b) const {
    int a[3], c[3];
    range(b, a, c);
    long s = 0;
    for (int m = 0; m < 8; ++m) {
      const int i = m & 1 ? c[0] + 1 : a[0], j = m & 2 ? c[1] + 1 : a[1], k = m & 4 ? c[2] + 1 : a[2];
      s += ((__builtin_popcount(unsigned(m)) & 1) ? -1 : 1) * long(cat(i, j, k));
    }
    return s != 0;
  }

 private:
  int n_ = 0;
  double lo_[3] = {0, 0, 0}, inv_[3] = {0, 0, 0};
  std::vector<int> sum_;
  int& at(int i, int j, int k) { return sum_[(std::size_t(i) * (n_ + 1) + std::size_t(j)) * (n_ + 1) + std::size_t(k)]; }
  int cat(int i, int j, int k) const { return sum_[(std::size_t(i) * (n_ + 1) + std::size_t(j)) * (n_ + 1) + std::size_t(k)]; }
  int index(double x, int d) const {
    const double t = std::floor((x - lo_[d]) * inv_[d]);
    return t < 0 ? 0 : (t > n_ - 1 ? n_ - 1 : int(t));
  }
  void range(const CGAL::Bbox_3& b, int* a, int* c) const {
    for (int d = 0; d < 3; ++d) a[d] = index(b.min(d), d), c[d] = index(b.max(d), d);
  }
  void prefix() {  // in place, inclusive, over all (n + 1)³ entries
    for (int i = 0; i <= n_; ++i)
      for (int j = 0; j <= n_; ++j)
        for (int k = 0; k <= n_; ++k) {
          int v = at(i, j, k);
          if (i > 0) v += at(i - 1, j, k);
          if (j > 0) v += at(i, j - 1, k);
          if (k > 0) v += at(i, j, k - 1);
          if (i > 0 && j > 0) v -= at(i - 1, j - 1, k);
          if (i > 0 && k > 0) v -= at(i - 1, j, k - 1);
          if (j > 0 && k > 0) v -= at(i, j - 1, k - 1);
          if (i > 0 && j > 0 && k > 0) v += at(i - 1, j - 1, k - 1);
          at(i, j, k) = v;
        }
  }
};

/// Runs body(lo, hi, block) over [0, n) in blocks of a fixed size on `threads` threads;
/// the blocks do not depend on `threads`, so per-block results are deterministic.
template <class F>
std::size_t for_blocks(std::size_t n, int threads, F&& body) {
  constexpr std::size_t kBlock = 1024;
  const std::size_t nb = (n + kBlock - 1) / kBlock;
  parallel_for(nb, threads, [&](std::size_t b) { body(b * kBlock, std::min(n, (b + 1) * kBlock), b); });
  return nb;
}

/// Candidate pairs, sorted by (a, b, fa, fb), duplicates removed. `domain` holds every cell.
/// Cost: one pass over the cells' bounding boxes (TouchGrid), then owner keys and faces of
/// the unchecked cells and of the checked cells that touch one, a sweep per face group.
/// The per-cell work and the sweeps run on `threads` threads (fixed blocks; the entries
/// are sorted before use, so the pairs do not depend on `threads`).
std::vector<Pair> candidate_pairs(const std::vector<DiagramCell>& cells,
                                  const std::vector<std::size_t>& unchecked, const CGAL::Bbox_3& domain,
                                  int threads) {
  // Only groups (plane, owner, label, face size) holding a face of an unchecked cell can
  // give a new pair: index those alone. Keys are hashed to 64 bits: a collision only adds
  // entries to the index (the groups below compare the full key).
  // wanted: the keys (with orientation) of the faces an unchecked cell could pair with, i.e.
  // its own faces' keys with the opposite orientation. A face of a checked cell enters the
  // index only if it is wanted; an unchecked cell's face enters if it is wanted or can pair
  // with a checked cell's face that entered.
  // Scratch reused across passes and calls (one merge runs at a time per calling thread;
  // the pool's threads write only into distinct elements).
  // (Bound to references here: a thread_local named inside a lambda run by a pool thread
  // would be that thread's own instance.)
  thread_local std::vector<std::uint64_t> tl_okey;
  thread_local KeyFilter tl_live_cell, tl_wanted, tl_found;
  thread_local TouchGrid tl_grid;
  thread_local std::vector<FaceEntry> tl_e;
  thread_local std::vector<std::vector<std::pair<int, int>>> tl_block_faces;
  thread_local std::vector<std::vector<Pair>> tl_block_pairs;
  auto& okey = tl_okey;
  auto &live_cell = tl_live_cell, &wanted = tl_wanted, &found = tl_found;
  auto& grid = tl_grid;
  auto& e = tl_e;
  auto& block_faces = tl_block_faces;
  auto& block_pairs = tl_block_pairs;
  std::size_t nfaces = 0;
  for (std::size_t ci : unchecked) nfaces += cells[ci].poly.faces.size();
  if (unchecked.empty()) return {};
  // With one thread the blocks run in order on the caller: plain key-filter writes and the
  // entries built at once (the same entries, sorted below).
  const bool par = threads > 1;
  e.clear();
  if (okey.size() < cells.size()) okey.resize(cells.size());  // (set below before every read)
  live_cell.reset(unchecked.size());
  wanted.reset(nfaces);
  found.reset(nfaces);
  auto cell_key = [&](std::size_t ci) { return mix(okey[ci], std::uint64_t(std::uint32_t(cells[ci].label))); };
  auto face_key = [&](std::size_t ci, const PolyFace& f, bool flip) {
    return mix(mix(cell_key(ci), std::uint64_t(std::uint32_t(f.plane.id)) << 1 | flip), f.loop.size());
  };
  // About one grid cell per cell, at most 48³ (its build is O(n³) per pass: small
  // diagrams get a small grid).
  const int n = std::clamp(int(std::cbrt(double(cells.size()))), 2, 48);
  grid.reset(domain, n);
  for_blocks(unchecked.size(), threads, [&](std::size_t lo, std::size_t hi, std::size_t) {
    for (std::size_t u = lo; u < hi; ++u) {
      const std::size_t ci = unchecked[u];
      okey[ci] = owner_key(cells[ci]);
      if (par) {
        live_cell.insert_atomic(cell_key(ci));
        for (const PolyFace& f : cells[ci].poly.faces) wanted.insert_atomic(face_key(ci, f, !f.plane.flip));
      } else {
        live_cell.insert(cell_key(ci));
        for (const PolyFace& f : cells[ci].poly.faces) wanted.insert(face_key(ci, f, !f.plane.flip));
      }
      grid.mark(cells[ci].poly.bbox);
    }
  });
  grid.finish();
  // The planes of the unchecked cells' faces (a dense bitmap by plane id: exact, and small
  // enough to stay in cache): a checked cell's face on another plane cannot pair, so most
  // checked cells are dropped here before any key is hashed.
  thread_local std::vector<std::uint64_t> tl_planes;
  auto& planes = tl_planes;
  planes.clear();
  for (std::size_t ci : unchecked)
    for (const PolyFace& f : cells[ci].poly.faces) {
      const std::size_t w = std::size_t(f.plane.id) >> 6;
      if (w >= planes.size()) planes.resize(w + 1, 0);
      planes[w] |= std::uint64_t(1) << (f.plane.id & 63);
    }
  auto plane_wanted = [&](int id) {
    const std::size_t w = std::size_t(id) >> 6;
    return w < planes.size() && (planes[w] >> (id & 63) & 1);
  };
  auto entry = [&](std::size_t ci, std::size_t fi) {
    const ConvexPolyhedron& p = cells[ci].poly;
    const PolyFace& f = p.faces[fi];
    FaceEntry x{f.plane.id, okey[ci], cells[ci].label, f.plane.flip, int(ci), int(fi),
                int(f.loop.size()), approx_bbox(p.vertices[std::size_t(f.loop[0])]), {}, {}};
    for (int d = 0; d < 3; ++d) x.min_sup[d] = x.bbox.max(d), x.max_inf[d] = x.bbox.min(d);
    for (int v : f.loop) {
      const CGAL::Bbox_3 b = approx_bbox(p.vertices[std::size_t(v)]);
      x.bbox += b;
      for (int d = 0; d < 3; ++d) {
        x.min_sup[d] = std::min(x.min_sup[d], b.max(d));
        x.max_inf[d] = std::max(x.max_inf[d], b.min(d));
      }
    }
    return x;
  };
  // Checked cells' wanted faces (their keys in `found`), then the unchecked cells' faces
  // that can pair with one of them or with another unchecked cell's face: (cell, face) per
  // block, then the entries built in parallel at their offsets (entries are ~100 bytes:
  // per-block copies of them doubled the index's memory).
  const std::size_t nblocks = (cells.size() + 1023) / 1024;
  if (block_faces.size() < nblocks) block_faces.resize(nblocks);
  const std::size_t nb_checked = for_blocks(cells.size(), threads, [&](std::size_t lo, std::size_t hi, std::size_t b) {
    std::vector<std::pair<int, int>>& out = block_faces[b];
    out.clear();
    for (std::size_t ci = lo; ci < hi; ++ci) {
      // (Dead cells, merge_cells' holes, have no faces and an empty box: skipped.)
      if (!cells[ci].merge_checked || cells[ci].poly.faces.empty() || !grid.touches(cells[ci].poly.bbox)) continue;
      const ConvexPolyhedron& p = cells[ci].poly;
      // The owner key first: it rejects ~40% of these cells, the plane bitmap almost none
      // (100 oblique sections); the lowest owner with the label alone rejects 3%.
      okey[ci] = owner_key(cells[ci]);
      if (!live_cell.has(cell_key(ci))) continue;
      for (std::size_t fi = 0; fi < p.faces.size(); ++fi) {
        if (!plane_wanted(p.faces[fi].plane.id)) continue;
        const std::uint64_t k = face_key(ci, p.faces[fi], p.faces[fi].plane.flip);
        if (!wanted.has(k)) continue;
        if (!par) {  // one thread: the entry at once (no second pass over the faces)
          found.insert(k);
          e.push_back(entry(ci, fi));
          continue;
        }
        found.insert_atomic(k);
        out.emplace_back(int(ci), int(fi));
      }
    }
  });
  // The unchecked cells' blocks follow the checked cells' ones.
  if (block_faces.size() < nb_checked + nblocks) block_faces.resize(nb_checked + nblocks);
  const std::size_t nb_unchecked = for_blocks(unchecked.size(), threads, [&](std::size_t lo, std::size_t hi, std::size_t b) {
    std::vector<std::pair<int, int>>& out = block_faces[nb_checked + b];
    out.clear();
    for (std::size_t u = lo; u < hi; ++u) {
      const std::size_t ci = unchecked[u];
      const ConvexPolyhedron& p = cells[ci].poly;
      for (std::size_t fi = 0; fi < p.faces.size(); ++fi) {
        const PolyFace& f = p.faces[fi];
        if (wanted.has(face_key(ci, f, f.plane.flip)) || found.has(face_key(ci, f, !f.plane.flip))) {
          if (par) out.emplace_back(int(ci), int(fi));
          else e.push_back(entry(ci, fi));
        }
      }
    }
  });
  if (par) {
    const std::size_t nb_all = nb_checked + nb_unchecked;
    std::vector<std::size_t> offset(nb_all + 1, 0);
    for (std::size_t b = 0; b < nb_all; ++b) offset[b + 1] = offset[b] + block_faces[b].size();
    e.resize(offset[nb_all]);
    parallel_for(nb_all, threads, [&](std::size_t b) {
      for (std::size_t k = 0; k < block_faces[b].size(); ++k)
        e[offset[b] + k] = entry(std::size_t(block_faces[b][k].first), std::size_t(block_faces[b][k].second));
    });
  }
  auto group = [](const FaceEntry& x) { return std::make_tuple(x.plane, x.owner, x.label, x.nverts); };
  std::sort(e.begin(), e.end(), [&](const FaceEntry& x, const FaceEntry& y) {
    if (group(x) != group(y)) return group(x) < group(y);
    return std::make_pair(x.cell, x.face) < std::make_pair(y.cell, y.face);
  });
  // Group starts, then the sweeps in parallel over runs of whole groups (~1024 entries each).
  std::vector<std::size_t> runs{0};
  for (std::size_t i = 1; i < e.size(); ++i)
    if (group(e[i]) != group(e[i - 1]) && i - runs.back() >= 1024) runs.push_back(i);
  runs.push_back(e.size());
  if (block_pairs.size() < runs.size()) block_pairs.resize(runs.size());
  parallel_for(runs.size() - 1, threads, [&](std::size_t r) {
    std::vector<Pair>& out = block_pairs[r];
    out.clear();
    std::vector<std::size_t> active[2];
    for (std::size_t i = runs[r]; i < runs[r + 1];) {
      std::size_t j = i;
      while (j < runs[r + 1] && group(e[j]) == group(e[i])) ++j;
      // Sweep over [i, j) along the axis in which the group's faces spread most (a plane
      // x = c would put every face at the same x): pair each face with the active faces of
      // the other orientation.
      double lo[3] = {HUGE_VAL, HUGE_VAL, HUGE_VAL}, hi[3] = {-HUGE_VAL, -HUGE_VAL, -HUGE_VAL};
      for (std::size_t k = i; k < j; ++k)
        for (int d = 0; d < 3; ++d) {
          lo[d] = std::min(lo[d], e[k].bbox.min(d));
          hi[d] = std::max(hi[d], e[k].bbox.max(d));
        }
      int axis = 0;
      for (int d = 1; d < 3; ++d)
        if (hi[d] - lo[d] > hi[axis] - lo[axis]) axis = d;
      std::sort(e.begin() + std::ptrdiff_t(i), e.begin() + std::ptrdiff_t(j),
                [axis](const FaceEntry& x, const FaceEntry& y) {
                  if (x.bbox.min(axis) != y.bbox.min(axis)) return x.bbox.min(axis) < y.bbox.min(axis);
                  return std::make_pair(x.cell, x.face) < std::make_pair(y.cell, y.face);
                });
      active[0].clear();
      active[1].clear();
      for (std::size_t k = i; k < j; ++k) {
        const FaceEntry& x = e[k];
        auto& other = active[x.flip ? 0 : 1];
        std::size_t w = 0;
        for (std::size_t o : other) {
          if (e[o].bbox.max(axis) < x.bbox.min(axis)) continue;  // no later face overlaps it
          other[w++] = o;
          if (CGAL::do_overlap(e[o].bbox, x.bbox) && e[o].cell != x.cell && may_be_same_polygon(e[o], x) &&
              !(cells[std::size_t(e[o].cell)].merge_checked && cells[std::size_t(x.cell)].merge_checked) &&
              same_owners(cells[std::size_t(e[o].cell)], cells[std::size_t(x.cell)])) {
            const FaceEntry& y = e[o];
            if (x.cell < y.cell) out.push_back({x.cell, x.face, y.cell, y.face});
            else out.push_back({y.cell, y.face, x.cell, x.face});
          }
        }
        other.resize(w);
        active[x.flip ? 1 : 0].push_back(k);
      }
      i = j;
    }
  });
  std::vector<Pair> out;
  for (std::size_t r = 0; r + 1 < runs.size(); ++r)
    out.insert(out.end(), block_pairs[r].begin(), block_pairs[r].end());
  std::sort(out.begin(), out.end(), [](const Pair& x, const Pair& y) {
    return std::tie(x.a, x.b, x.fa, x.fb) < std::tie(y.a, y.b, y.fa, y.fb);
  });
  out.erase(std::unique(out.begin(), out.end(),
                        [](const Pair& x, const Pair& y) {
                          return std::tie(x.a, x.b, x.fa, x.fb) == std::tie(y.a, y.b, y.fa, y.fb);
                        }),
            out.end());
  return out;
}

}  // namespace

bool union_is_convex(const ConvexPolyhedron& a, int fa, const ConvexPolyhedron& b, int fb,
                     const PlaneTable& t) {
  const PolyFace& A = a.faces[std::size_t(fa)];
  const PolyFace& B = b.faces[std::size_t(fb)];
  XSECT_CHECK(A.plane.id == B.plane.id && A.plane.flip != B.plane.flip,
              "merge test of faces not on one plane with opposite orientations");
  // A ⊆ p⁻ and B ⊆ p⁺, so A ∪ B = H_A ∩ H_B (the other halfspaces of both) iff B ⊆ H_A
  // and A ⊆ H_B: vertex side tests (implicit vertices: integer determinants, never the
  // lazy points' exact values). This also makes the faces on p one polygon (A ∩ p = H_A ∩
  // H_B ∩ p = B ∩ p). The vertices on p are tested too: those on a face plane of the other
  // cell through them are free when it is one of their defining planes (the same neighbour
  // planes on both sides), exact otherwise (a crease along the common face).
  return inside_other_planes(a, fa, b, t) && inside_other_planes(b, fb, a, t);
}

namespace {

/// A ∪ B built from the two cells' own vertices (no new construction), for the case where
/// the common faces are one polygon (union_is_convex): B's vertex on the face is the A vertex
/// between the same two neighbour planes, or where they differ (a crease along the common
/// face) the A vertex it equals exactly. Coplanar faces of A and B are joined (their common
/// edges cancel); points of the old common face left on fewer than three faces (now inside
/// an edge) are dropped. Returns nothing where the correspondence is ambiguous (collinear
/// vertices); the caller then clips. Flat vectors and linear searches throughout (the
/// faces have a handful of edges; the maps this used were most of a merge's cost).
std::optional<ConvexPolyhedron> join_direct(const ConvexPolyhedron& a, int fa, const ConvexPolyhedron& b,
                                            int fb, const PlaneTable& t) {
  thread_local Corners ca, cb;
  corners(a, fa, ca);
  corners(b, fb, cb);
  const auto& la = a.faces[std::size_t(fa)].loop;
  const auto& lb = b.faces[std::size_t(fb)].loop;
  auto closed = [](const Corners& c) {
    for (std::size_t i = 0; i < c.in.size(); ++i)
      if (c.in[i] < 0 || c.out[i] < 0) return false;
    return true;
  };
  if (!closed(ca) || !closed(cb) || ca.in.size() != cb.in.size()) return std::nullopt;
  const std::size_t n = la.size();
  // B's loop runs the other way round: A's corner (in g1, out g2) is B's (in g2, out g1).
  bool by_corners = true;  // A's corners are distinct (no collinear vertices)
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t k = 0; k < i; ++k)
      if (ca.in[i] == ca.in[k] && ca.out[i] == ca.out[k]) by_corners = false;
  std::vector<int> map_b(b.vertices.size(), -1);
  // Defining planes (polyhedron_convex.h) travel with the vertices when both cells have
  // them: a vertex is the same point of the same three planes in the union.
  const bool implicit = a.vplanes.size() == a.vertices.size() && b.vplanes.size() == b.vertices.size();
  if (!by_corners && !implicit) return std::nullopt;
  // Is B's vertex v A's vertex u? Exactly: v lies on u's three defining planes (which meet
  // in the one point u), by vertex_side (0 for a defining plane of v without arithmetic).
  auto same_point = [&](int v, int u) {
    const VertexPlanes &pv = b.vplanes[std::size_t(v)], &pu = a.vplanes[std::size_t(u)];
    for (int m = 0; m < 3; ++m)
      if (vertex_side(b.vertices[std::size_t(v)], pv, OrientedPlane{pu[std::size_t(m)], false}, t) != 0) return false;
    return true;
  };
  std::vector<K::Point_3> all = a.vertices;
  std::vector<VertexPlanes> all_planes;
  if (implicit) all_planes = a.vplanes;
  thread_local std::vector<char> used_a;
  used_a.assign(a.vertices.size(), 0);
  for (std::size_t i = 0; i < n; ++i) {
    int found = -1;
    if (by_corners)
      for (std::size_t k = 0; k < n && found < 0; ++k)
        if (ca.out[k] == cb.in[i] && ca.in[k] == cb.out[i]) found = la[k];
    // A crease along the common face (its edges on different neighbour planes in A and B):
    // the same polygon (union_is_convex), so every vertex of B's face is one of A's.
    if (found < 0 && implicit)
      for (std::size_t k = 0; k < n && found < 0; ++k)
        if (!used_a[std::size_t(la[k])] && same_point(lb[i], la[k])) found = la[k];
    if (found < 0 || map_b[std::size_t(lb[i])] >= 0 || used_a[std::size_t(found)]) return std::nullopt;
    map_b[std::size_t(lb[i])] = found;
    used_a[std::size_t(found)] = 1;
  }
  for (std::size_t v = 0; v < b.vertices.size(); ++v)
    if (map_b[v] < 0) {
      map_b[v] = int(all.size());
      all.push_back(b.vertices[v]);
      if (implicit) all_planes.push_back(b.vplanes[v]);
    }
  // Faces; coplanar pairs joined by cancelling opposite directed edges. Groups by oriented
  // plane in order of first appearance (A's faces, then B's).
  struct Group {
    OrientedPlane plane;
    std::vector<std::pair<int, int>> edges;
  };
  std::vector<Group> groups;
  auto add = [&](const PolyFace& f, const std::vector<int>* remap) {
    Group* g = nullptr;
    for (auto& x : groups)
      if (x.plane.id == f.plane.id && x.plane.flip == f.plane.flip) g = &x;
    if (!g) {
      groups.push_back({f.plane, {}});
      g = &groups.back();
    }
    const std::size_t m = f.loop.size();
    for (std::size_t k = 0; k < m; ++k) {
      int x = f.loop[k], y = f.loop[(k + 1) % m];
      if (remap) x = (*remap)[std::size_t(x)], y = (*remap)[std::size_t(y)];
      g->edges.emplace_back(x, y);
    }
  };
  for (std::size_t g = 0; g < a.faces.size(); ++g)
    if (int(g) != fa) add(a.faces[g], nullptr);
  for (std::size_t g = 0; g < b.faces.size(); ++g)
    if (int(g) != fb) add(b.faces[g], &map_b);
  ConvexPolyhedron out;
  std::vector<int> faces_at(all.size(), 0);
  thread_local std::vector<int> next;
  next.assign(all.size(), -1);
  for (const Group& g : groups) {
    std::size_t kept = 0;
    int start = -1;
    for (const auto& [x, y] : g.edges) {
      bool shared = false;  // by the two joined faces
      for (const auto& [u, w] : g.edges) shared |= u == y && w == x;
      if (shared) continue;
      if (next[std::size_t(x)] >= 0) return std::nullopt;
      next[std::size_t(x)] = y;
      ++kept;
      if (start < 0 || x < start) start = x;  // smallest vertex: a deterministic loop
    }
    if (kept < 3) return std::nullopt;
    PolyFace f{g.plane, {}};
    int v = start;
    do {
      f.loop.push_back(v);
      const int w = next[std::size_t(v)];
      if (w < 0 || f.loop.size() > kept) return std::nullopt;
      v = w;
    } while (v != start);
    if (f.loop.size() != kept) return std::nullopt;
    for (const auto& [x, y] : g.edges) next[std::size_t(x)] = -1;
    for (int x : f.loop) ++faces_at[std::size_t(x)];
    out.faces.push_back(std::move(f));
  }
  // Points on fewer than three faces are inside an edge now: drop them, then compact.
  std::vector<int> remap(all.size(), -1);
  for (auto& f : out.faces) {
    std::size_t w = 0;
    for (int x : f.loop)
      if (faces_at[std::size_t(x)] >= 3) {
        if (remap[std::size_t(x)] < 0) {
          remap[std::size_t(x)] = int(out.vertices.size());
          out.vertices.push_back(all[std::size_t(x)]);
          if (implicit) out.vplanes.push_back(all_planes[std::size_t(x)]);
        }
        f.loop[w++] = remap[std::size_t(x)];
      }
    if (w < 3) return std::nullopt;
    f.loop.resize(w);
  }
  out.update_bbox();
  return out;
}

}  // namespace

ConvexPolyhedron merge_union(const ConvexPolyhedron& a, int fa, const ConvexPolyhedron& b, int fb,
                             const ConvexPolyhedron& box, const PlaneTable& t) {
  if (auto j = join_direct(a, fa, b, fb, t)) return std::move(*j);
  std::vector<OrientedPlane> planes;
  for (const auto& [p, skip] : {std::make_pair(&a, fa), std::make_pair(&b, fb)})
    for (std::size_t g = 0; g < p->faces.size(); ++g)
      if (int(g) != skip) planes.push_back(p->faces[g].plane);
  ConvexPolyhedron cur = box;
  std::vector<std::pair<int, bool>> seen;
  for (const OrientedPlane& h : planes) {
    if (std::find(seen.begin(), seen.end(), std::make_pair(h.id, h.flip)) != seen.end()) continue;
    seen.emplace_back(h.id, h.flip);
    ClipResult r = clip(cur, h, t);
    XSECT_CHECK(r.inside, "merged cell is empty");
    cur = std::move(*r.inside);
  }
  return cur;
}

void remove_dead_cells(std::vector<DiagramCell>& cells) {
  std::size_t w = 0;
  for (std::size_t ci = 0; ci < cells.size(); ++ci)
    if (!cells[ci].poly.faces.empty()) {
      if (w != ci) cells[w] = std::move(cells[ci]);
      ++w;
    }
  cells.resize(w);
}

MergeStats merge_cells(std::vector<DiagramCell>& cells, const ConvexPolyhedron& box,
                       const PlaneTable& t, int threads, int max_passes,
                       std::size_t min_merges, std::size_t* dead) {
  MergeStats st;
  // The cells not checked yet: found once; after a pass they are the merged cells (all
  // others are checked then).
  std::vector<std::size_t> unchecked;
  for (std::size_t ci = 0; ci < cells.size(); ++ci)
    if (!cells[ci].merge_checked) unchecked.push_back(ci);
  std::size_t removed = 0;  // dead cells made by this call
  while (st.passes < std::size_t(max_passes) && !unchecked.empty()) {
    ++st.passes;
    const std::vector<Pair> pairs = candidate_pairs(cells, unchecked, box.bbox, threads);
    st.candidates += pairs.size();
    std::vector<char> ok(pairs.size(), 0);
    parallel_for(pairs.size(), threads, [&](std::size_t k) {
      const Pair& q = pairs[k];
      ok[k] = union_is_convex(cells[std::size_t(q.a)].poly, q.fa, cells[std::size_t(q.b)].poly, q.fb, t);
    });
    std::vector<char> used(cells.size(), 0);
    std::vector<Pair> chosen;
    for (std::size_t k = 0; k < pairs.size(); ++k) {
      const Pair& q = pairs[k];
      if (!ok[k] || used[std::size_t(q.a)] || used[std::size_t(q.b)]) continue;
      used[std::size_t(q.a)] = used[std::size_t(q.b)] = 1;
      chosen.push_back(q);
    }
    for (std::size_t ci : unchecked) cells[ci].merge_checked = true;
    unchecked.clear();
    if (chosen.empty()) break;
    // Each cell is in at most one chosen pair: a's polyhedron is replaced by the union and
    // b's released on the pool (b's slot stays as a dead cell: no faces, checked).
    parallel_for(chosen.size(), threads, [&](std::size_t k) {
      const Pair& q = chosen[k];
      ConvexPolyhedron u = merge_union(cells[std::size_t(q.a)].poly, q.fa, cells[std::size_t(q.b)].poly, q.fb, box, t);
      cells[std::size_t(q.a)].poly = std::move(u);
      cells[std::size_t(q.b)].poly = ConvexPolyhedron();
    });
    for (const Pair& q : chosen) {  // a ascending: the next pass's unchecked cells in order
      DiagramCell& a = cells[std::size_t(q.a)];
      DiagramCell& b = cells[std::size_t(q.b)];
      a.merge_checked = false;
      // Same owners; a label known on both parts stays known, else it is not known.
      if (a.uniform != b.uniform) a.uniform = -1;
      b = DiagramCell();
      b.merge_checked = true;
      unchecked.push_back(std::size_t(q.a));
    }
    removed += chosen.size();
    st.merges += chosen.size();
    if (chosen.size() < min_merges) break;  // the rest stays unchecked for a later call
  }
  // The merged cells are left unchecked for a later call when the passes stopped early.
  if (dead) {
    *dead += removed;
    if (3 * *dead > cells.size()) {
      remove_dead_cells(cells);
      *dead = 0;
    }
  } else if (removed) {
    remove_dead_cells(cells);
  }
  return st;
}

}  // namespace xsect::core::internal
