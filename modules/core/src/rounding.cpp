// The exact conforming mesh -> doubles (internal/rounding.h, docs/core.md "rounding").
//
// Rounding every exact vertex to its nearest double moves it by at most half an ulp per
// coordinate. Where the exact complex has features at that scale (input contours that
// should meet but differ in the last bits, near-coincident planes), triangles can become
// degenerate or flipped, or intersect their neighbours. Defects are found exactly on the
// doubles, by the predicates the validator uses (meshing::find_soup_defects) plus the
// orientation of each triangle against its group's exact plane, and repaired by local
// operations that keep every label surface closed and oriented by construction:
//   - flip of an edge inside a planar group;
//   - insertion of a vertex into an edge (every triangle on the edge is split there);
//   - insertion of a vertex into a triangle (split in three);
//   - collapse of one vertex onto another (triangles containing both vanish; pairs of
//     triangles that then cancel on every label surface are removed together).
// Candidates come from the vertices and edges of the defective triangles and are tried in
// order of the geometric change they make (0 for a flip, the exact distance of the inserted
// vertex from the edge or plane, the exact length of a collapsed edge): there is no
// threshold. An operation is applied only when the exact defect count of everything it can
// touch strictly drops, so the total count falls with every repair and the loop ends.
// Last for a coincident pair, the fusion of a flat pocket (a label's part between two
// triangles on the same vertices: fuse()).
// Where no single edit lowers the count anywhere (parts of a label thinner than the doubles:
// near-coincident planes), an extended pass: cluster collapses (a group of vertices closer
// together than the doubles hold, onto one of them: clusters()) and trials (an edit applied
// whatever it does, then the defects it made repaired by single edits; the sequence kept
// only when the count fell in all: trial()). Meshes the single edits repair never get there.
// Then, with nothing degenerate or intersecting, inverted pockets (a pocket thinner than
// the doubles, turned inside out: no triangle flipped against its own plane, none
// intersecting) by the validator's winding rule (meshing::winding_violations), repaired by
// the same candidates, then by removing an inverted closed shell (shell()), cluster
// collapses and trials, and last by handing a thin part of a label, closed by itself, to a
// neighbour (hand_overs(): an inverted layer of 0 between two labels shows as an overlap)
// (see repair_pockets). A single collapse may not flip or degenerate a triangle it moves.
// Where defects remain, the whole repair runs again from the exact mesh with one more rule
// (an edge insertion that fails alone is tried as a trial before any costlier collapse:
// repair_pass(), round_exact_mesh()), kept when it leaves fewer defects; where both leave
// defects, a third run in which no single edit may add a decided winding-rule violation
// (adds_pocket()); where all three do, a fourth with the second's rule in which no edit may
// make two triangles on the same corners, a label between them, that the contour rules
// forbid fusing (makes_unfusable_pair()), and in which an inverted thin part that faces one
// label only, which neither a removal nor a hand-over may touch, is turned right side out
// (reversals()).
// What remains is reported, never hidden.
// Input contour vertices (ExactMesh::contour) are never collapsed away, and no edit may
// leave one without a triangle (a collapse onto it whose triangles cancel). No edit may
// leave an input contour edge uncovered that was covered (ExactMesh::contour_edges): after
// the edit, a walk along mesh edges through vertices on the edge must still get from one
// end to the other, "on" and "forward" judged as the validator's interpolation check judges
// them (meshing::kContourMatchRelative of the mesh's diagonal, halved: stricter than the
// validator). That is a check on the output precision, not a tolerance in the geometry:
// repairs that move a contour edge by an ulp stay allowed, bending it is refused.
// Cost: one full-mesh defect search per pass (box intersection + exact tests, like one
// validator pass), and per candidate a linear bounding-box scan of the triangles plus
// exact tests on the few that meet it.
#include "internal/rounding.h"

#include <CGAL/Bbox_3.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <functional>
#include <map>
#include <optional>
#include <set>
#include <sstream>
#include <tuple>

#include "internal/diagram_parallel.h"
#include "xsect/meshing/contour_tolerance.h"
#include "xsect/meshing/soup_defects.h"
#include "xsect/meshing/winding.h"

namespace xsect::core::internal {
namespace {

using meshing::Tri;

/// A proposed local change: existing triangles removed, new ones added (with their group).
struct Edit {
  std::vector<int> killed;
  std::vector<std::pair<Tri, int>> added;
  FT cost;  ///< geometric change; candidates are tried by increasing cost
  int kind = 0;  ///< tie-break: 0 flip, 1 edge insertion, 2 face insertion, 3 collapse, 4 fusion (tried last)
};

class Repairer {
 public:
  /// `insertion_trials`: the second run's rule (repair_pass(); round_exact_mesh());
  /// `pocket_guard`: the third run's (try_edit(); round_exact_mesh()); `insertion_trials`,
  /// `pair_guard` and `reversals`: the fourth run's (try_edit(), makes_unfusable_pair();
  /// repair_pockets(), reversals()).
  Repairer(const ExactMesh& em, RoundingReport& rr, int threads, bool insertion_trials = false,
           bool pocket_guard = false, bool pair_guard = false, bool reversals = false)
      : em_(em), rr_(rr), threads_(threads), insertion_trials_(insertion_trials), pocket_guard_(pocket_guard),
        pair_guard_(pair_guard), reversals_(reversals) {}

  meshing::InterfaceMesh run() {
    to_doubles();
    // One full defect search per pass; the last one is reused by finish() (a pass that
    // repairs nothing changes nothing).
    Defects d = global_defects();
    for (int pass = 0; pass < kMaxPasses && !(d.bad.empty() && d.pairs.empty()); ++pass) {
      // A pass in which no single edit helps is followed by an extended one: cluster
      // collapses, then trials (an edit applied whatever it does, then the defects it made
      // repaired; kept when the count fell: trial()). Meshes that single edits repair never
      // get there, so their output is unchanged.
      if (!repair_pass(d) && !repair_pass(d, /*extended=*/true)) break;
      d = global_defects();
    }
    // Inverted pockets: decidable (and looked for) once no triangle is degenerate or
    // intersects another; a triangle flipped against its own plane may be left (it is often
    // a face of the pocket). Their edits add no local defect.
    const bool degenerate = std::any_of(d.bad.begin(), d.bad.end(), [&](int k) {
      return sign_of(t_[std::size_t(k)], group_[std::size_t(k)]) == CGAL::ZERO;
    });
    if (d.pairs.empty() && !degenerate && repair_pockets()) d = global_defects();
    return finish(d);
  }

 private:
  static constexpr int kMaxPasses = 64;  // each pass repairs or stops; the count only falls
  static constexpr int kTrialSteps = 8;  // repairs after a trial edit (a search bound)
  static constexpr std::size_t kMaxShell = 16;  // triangles of a shell (shell(); a search bound)
  static constexpr std::size_t kMaxParts = 8;   // closed sets tried per hand-over (a search bound)
  static constexpr std::size_t kMaxPart = 32;   // triangles of a handed-over part (a search bound)

  /// A group's plane and labels: the exact mesh's groups, then groups the repair made (a
  /// fused pocket's triangle, fuse()), found again by (plane, front, back).
  struct GroupMeta {
    const K::Plane_3* plane;
    std::int32_t front, back, owner;
  };
  mutable std::vector<GroupMeta> gm_;
  mutable std::map<std::tuple<const K::Plane_3*, std::int32_t, std::int32_t>, int> made_groups_;
  /// A group made by the repair for `plane` (an exact-mesh group's) with these labels, ranked
  /// after every exact-mesh group in the order it is first asked for.
  int group_with(const K::Plane_3* plane, std::int32_t front, std::int32_t back, std::int32_t owner) const {
    auto [it, fresh] = made_groups_.emplace(std::make_tuple(plane, front, back), int(gm_.size()));
    if (fresh) {
      gm_.push_back({plane, front, back, owner});
      rank_.push_back(int(rank_.size()));
    }
    return it->second;
  }

  struct Defects {
    std::vector<int> bad;                        // triangles not positive on the doubles
    std::vector<std::pair<int, int>> pairs;      // intersecting triangles
  };

  const ExactMesh& em_;
  RoundingReport& rr_;
  int threads_ = 1;
  bool insertion_trials_ = false;
  bool pocket_guard_ = false;
  bool pair_guard_ = false;
  bool reversals_ = false;
  std::vector<Point3> v_;
  std::vector<K::Point_3> kp_;
  std::vector<Tri> t_;
  std::vector<int> group_;
  std::vector<char> alive_;
  std::vector<CGAL::Bbox_3> box_;
  std::vector<std::vector<int>> inc_;  // vertex -> triangles (dead entries skipped)
  std::vector<char> contour_;          // vertex is an input contour vertex: never collapsed
  mutable std::vector<int> rank_;      // group -> its place in the canonical group order
  // Input contour edges (by their number in ExactMesh::contour_edges): end vertices, whether
  // the mesh covers them (only those are kept covered), and per vertex the edges it is on.
  struct ContourEdge {
    int a = -1, b = -1;
    bool covered = false;
  };
  std::vector<ContourEdge> cedge_;
  std::vector<std::vector<int>> on_cedge_;
  double ctol_ = 0;
  std::vector<std::pair<int, meshing::WindingViolation>> pockets_left_;  // (triangle, violation)
  long last_delta_ = 0;  // exact defect count after - before of the last applied edit

  // Exact vertices whose nearest doubles coincide are one vertex of the output (output
  // precision; no tolerance); triangles collapsed by that are dropped.
  // The repair's result depends on the order it meets vertices, triangles and defects in;
  // that order is made canonical here (vertices by their doubles, groups by labels and
  // exact plane, triangles by vertex ids), so the output depends on the exact mesh only,
  // not on how the stages before numbered it (e.g. the diagram's insertion order).
  void to_doubles() {
    std::vector<Point3> all(em_.points.size());
    for (std::size_t i = 0; i < em_.points.size(); ++i) {
      const K::Point_3& p = em_.points[i];
      const std::array<double, 3> d =
          em_.doubles.size() == em_.points.size()
              ? em_.doubles[i]
              : std::array<double, 3>{CGAL::to_double(p.x().exact()), CGAL::to_double(p.y().exact()),
                                      CGAL::to_double(p.z().exact())};
      all[i] = {d[0], d[1], d[2]};
    }
    std::vector<std::size_t> first;
    const std::vector<std::size_t> ids = meshing::equal_coordinate_ids(all, &first);
    // Canonical numbering: the distinct doubles in lexicographic order.
    std::vector<std::size_t> by_xyz(first.size());
    for (std::size_t k = 0; k < by_xyz.size(); ++k) by_xyz[k] = k;
    std::sort(by_xyz.begin(), by_xyz.end(), [&](std::size_t a, std::size_t b) {
      const Point3 &p = all[first[a]], &q = all[first[b]];
      return std::tie(p.x, p.y, p.z) < std::tie(q.x, q.y, q.z);
    });
    std::vector<int> rank(first.size());
    v_.reserve(first.size());
    kp_.reserve(first.size());
    for (std::size_t r = 0; r < by_xyz.size(); ++r) {
      rank[by_xyz[r]] = int(r);
      const Point3& p = all[first[by_xyz[r]]];
      v_.push_back(p);
      kp_.emplace_back(p.x, p.y, p.z);
    }
    std::vector<int> rep(em_.points.size());
    for (std::size_t i = 0; i < em_.points.size(); ++i) rep[i] = rank[ids[i]];
    rr_.merged_vertices = em_.points.size() - v_.size();
    contour_.assign(v_.size(), 0);
    for (std::size_t i = 0; i < em_.contour.size(); ++i)
      if (em_.contour[i]) contour_[std::size_t(rep[i])] = 1;
    inc_.resize(v_.size());
    std::vector<int> order(em_.groups.size());
    for (std::size_t g = 0; g < order.size(); ++g) order[g] = int(g);
    auto plane_less = [](const K::Plane_3& a, const K::Plane_3& b) {
      for (int k = 0; k < 4; ++k) {
        const FT& x = k == 0 ? a.a() : k == 1 ? a.b() : k == 2 ? a.c() : a.d();
        const FT& y = k == 0 ? b.a() : k == 1 ? b.b() : k == 2 ? b.c() : b.d();
        const CGAL::Comparison_result c = CGAL::compare(x, y);
        if (c != CGAL::EQUAL) return c == CGAL::SMALLER;
      }
      return false;
    };
    std::stable_sort(order.begin(), order.end(), [&](int i, int j) {
      const ExactGroup &a = em_.groups[std::size_t(i)], &b = em_.groups[std::size_t(j)];
      if (a.front != b.front) return a.front < b.front;
      if (a.back != b.back) return a.back < b.back;
      return plane_less(a.plane, b.plane);
    });
    // Contour edges: chains of exact points in order along each input edge.
    on_cedge_.resize(v_.size());
    for (const auto& [a, b, c] : em_.contour_edges) {
      if (std::size_t(c) >= cedge_.size()) cedge_.resize(std::size_t(c) + 1);
      ContourEdge& ce = cedge_[std::size_t(c)];
      const int ra = rep[std::size_t(a)], rb = rep[std::size_t(b)];
      if (ce.a < 0) ce.a = ra;
      ce.b = rb;
      for (int x : {ra, rb}) {
        auto& on = on_cedge_[std::size_t(x)];
        if (std::find(on.begin(), on.end(), c) == on.end()) on.push_back(c);
      }
    }
    if (!v_.empty()) {
      double lo[3] = {HUGE_VAL, HUGE_VAL, HUGE_VAL}, hi[3] = {-HUGE_VAL, -HUGE_VAL, -HUGE_VAL};
      for (const Point3& p : v_) {
        const double c[3] = {p.x, p.y, p.z};
        for (int k = 0; k < 3; ++k) lo[k] = std::min(lo[k], c[k]), hi[k] = std::max(hi[k], c[k]);
      }
      const double diag = std::sqrt((hi[0] - lo[0]) * (hi[0] - lo[0]) + (hi[1] - lo[1]) * (hi[1] - lo[1]) +
                                    (hi[2] - lo[2]) * (hi[2] - lo[2]));
      ctol_ = 0.5 * meshing::kContourMatchRelative * diag;
    }
    gm_.clear();
    for (const ExactGroup& g : em_.groups) gm_.push_back({&g.plane, g.front, g.back, g.owner});
    rank_.assign(em_.groups.size(), 0);
    for (std::size_t r = 0; r < order.size(); ++r) rank_[std::size_t(order[r])] = int(r);
    for (int g : order) {
      std::vector<Tri> tris;
      for (Tri t : em_.groups[std::size_t(g)].tris) {
        for (auto& x : t) x = rep[std::size_t(x)];
        if (t[0] == t[1] || t[1] == t[2] || t[0] == t[2]) continue;  // collapsed by the merge
        while (t[0] > t[1] || t[0] > t[2]) t = Tri{t[1], t[2], t[0]};  // lowest vertex first
        tris.push_back(t);
      }
      std::sort(tris.begin(), tris.end());
      for (const Tri& t : tris) add(t, g);
    }
    const Edit none;
    for (std::size_t c = 0; c < cedge_.size(); ++c)
      if (cedge_[c].a >= 0) cedge_[c].covered = covered_after(int(c), none);
  }

  int add(const Tri& t, int g) {
    const int id = int(t_.size());
    t_.push_back(t);
    group_.push_back(g);
    alive_.push_back(1);
    box_.push_back(bbox(t));
    for (int x : t) inc_[std::size_t(x)].push_back(id);
    return id;
  }
  CGAL::Bbox_3 bbox(const Tri& t) const {
    return kp_[std::size_t(t[0])].bbox() + kp_[std::size_t(t[1])].bbox() + kp_[std::size_t(t[2])].bbox();
  }

  /// Exact orientation of the doubles of t against the exact plane of group g.
  CGAL::Sign sign_of(const Tri& t, int g) const {
    const K::Point_3 &a = kp_[std::size_t(t[0])], &b = kp_[std::size_t(t[1])], &c = kp_[std::size_t(t[2])];
    return CGAL::sign(CGAL::cross_product(b - a, c - a) * gm_[std::size_t(g)].plane->orthogonal_vector());
  }

  /// Intersecting pairs among `tris` (with groups), as index pairs into `tris`.
  std::vector<std::pair<std::size_t, std::size_t>> pairs_of(const std::vector<Tri>& tris) const {
    std::map<int, std::int32_t> local;
    std::vector<Point3> pts;
    std::vector<Tri> lt;
    lt.reserve(tris.size());
    for (const Tri& t : tris) {
      Tri l;
      for (int e = 0; e < 3; ++e) {
        auto [it, fresh] = local.emplace(t[std::size_t(e)], std::int32_t(pts.size()));
        if (fresh) pts.push_back(v_[std::size_t(t[std::size_t(e)])]);
        l[std::size_t(e)] = it->second;
      }
      lt.push_back(l);
    }
    return meshing::find_soup_defects(pts, lt).intersecting;
  }

  Defects global_defects() const {
    Defects d;
    std::vector<Tri> tris;
    std::vector<int> ids;
    // The orientations on the pool (one flag per triangle; collected in order).
    std::vector<char> positive(t_.size(), 1);
    parallel_for(t_.size(), threads_, [&](std::size_t i) {
      if (alive_[i]) positive[i] = sign_of(t_[i], group_[i]) == CGAL::POSITIVE;
    });
    for (std::size_t i = 0; i < t_.size(); ++i) {
      if (!alive_[i]) continue;
      if (!positive[i]) d.bad.push_back(int(i));
      tris.push_back(t_[i]);
      ids.push_back(int(i));
    }
    const meshing::ParallelLoop loop = [this](std::size_t n, const std::function<void(std::size_t)>& body) {
      parallel_for(n, threads_, body);
    };
    for (const auto& [a, b] : meshing::find_soup_defects(v_, tris, loop).intersecting)
      d.pairs.emplace_back(ids[a], ids[b]);
    return d;
  }

  /// Exact defect count of the triangles `mine` (given as (tri, group)) together with the
  /// alive neighbours `others`: bad orientations of `mine` plus intersecting pairs with at
  /// least one triangle of `mine`.
  std::size_t local_count(const std::vector<std::pair<Tri, int>>& mine, const std::vector<int>& others) const {
    std::size_t n = 0;
    std::vector<Tri> tris;
    for (const auto& [t, g] : mine) {
      if (sign_of(t, g) != CGAL::POSITIVE) ++n;
      tris.push_back(t);
    }
    for (int o : others) tris.push_back(t_[std::size_t(o)]);
    for (const auto& [a, b] : pairs_of(tris))
      if (a < mine.size()) ++n;
    return n;
  }

  /// Applies `e` when it strictly lowers the exact defect count of everything it touches;
  /// with `better` (the pocket repair), when it does not raise that count and `better()`
  /// holds after applying it (else it is taken back).
  bool try_edit(const Edit& e, const std::function<bool()>& better = {}, bool force = false) {
    if (drops_contour_vertex(e) || uncovers_contour_edge(e)) return false;  // before the exact counts
    // The fourth run: no edit (forced ones in trials included; not the fusion itself) may
    // make a flat pocket that no fusion can remove (makes_unfusable_pair()).
    if (pair_guard_ && e.kind != 4 && makes_unfusable_pair(e)) return false;
    // A collapse may not leave a triangle it moves flipped or degenerate against its own
    // plane, even where the count falls: a collapse of real length moves a vertex off the
    // plane of the triangles it drags along (stress seed 1862: 0.29 mm, vertex 63 onto 53,
    // repaired three defects and flipped a 0.012 mm² triangle whose group's plane 53 is
    // 0.19 mm from), a defect of the repair's own that no edit repairs afterwards.
    if (!force && e.kind == 3)
      for (const auto& [t, g] : e.added)
        if (sign_of(t, g) != CGAL::POSITIVE) return false;
    std::vector<std::pair<Tri, int>> before;
    CGAL::Bbox_3 region;
    for (int k : e.killed) {
      before.emplace_back(t_[std::size_t(k)], group_[std::size_t(k)]);
      region += box_[std::size_t(k)];
    }
    for (const auto& [t, g] : e.added) region += bbox(t);
    std::vector<int> others;
    for (std::size_t i = 0; i < t_.size(); ++i)
      if (alive_[i] && CGAL::do_overlap(box_[i], region) &&
          std::find(e.killed.begin(), e.killed.end(), int(i)) == e.killed.end())
        others.push_back(int(i));
    const std::size_t after_count = local_count(e.added, others), before_count = local_count(before, others);
    if (!force && (better ? after_count > before_count : after_count >= before_count)) return false;
    if (pocket_guard_ && !force && !better && adds_pocket(e)) return false;
    last_delta_ = long(after_count) - long(before_count);
    // Vertices the edit puts on a contour edge it touches (e.g. one inserted into it) are
    // on that edge from now on, for later checks.
    for (int c : touched_contour_edges(e))
      for (const auto& [t, g] : e.added)
        for (int w : t) {
          auto& on = on_cedge_[std::size_t(w)];
          if (std::find(on.begin(), on.end(), c) == on.end() && on_contour_edge(c, w)) on.push_back(c);
        }
    for (int k : e.killed) alive_[std::size_t(k)] = 0;
    const std::size_t first_added = t_.size();
    for (const auto& [t, g] : e.added) add(t, g);
    if (better && !better()) {  // take it back (the added triangles stay, dead)
      for (std::size_t i = first_added; i < t_.size(); ++i) alive_[i] = 0;
      for (int k : e.killed) alive_[std::size_t(k)] = 1;
      return false;
    }
    ++rr_.repairs;
    if (e.kind == 3 || e.kind == 5) rr_.max_collapse = std::max(rr_.max_collapse, std::sqrt(CGAL::to_double(e.cost)));
    return true;
  }

  /// The fourth run's rule (round_exact_mesh()): whether `e` makes a triangle with the
  /// corners of an alive one (not one it removes) such that the two are a flat pocket
  /// (fuse(): a label between them) whose fusion the contour rules would refuse, i.e. the
  /// two alone would carry an input contour vertex or a covered piece of an input contour
  /// edge. Such a pair is a defect no edit removes: a layer of a label of zero thickness on
  /// the doubles whose rim is an input contour edge. Stress seed 12448 (docs/core.md,
  /// Known failures, fixed): a face insertion of 3.4e-3 mm put the upper sheet of a layer of
  /// label 3 onto the lower one's rim triangle (230, 203, 205), whose edge 203-230 is a
  /// contour edge carried by the two alone; every run ended on that pair. Exact (corners
  /// and labels), no threshold.
  bool makes_unfusable_pair(const Edit& e) const {
    auto killed = [&](int j) { return std::find(e.killed.begin(), e.killed.end(), j) != e.killed.end(); };
    for (std::size_t i = 0; i < e.added.size(); ++i) {
      const auto& [t, g] = e.added[i];
      for (int j : alive_incident(t[0])) {
        if (killed(j)) continue;
        const int orient = same_corners(t_[std::size_t(j)], t);
        if (orient == 0) continue;
        const std::optional<std::pair<std::int32_t, std::int32_t>> labels =
            fused_labels(group_[std::size_t(j)], g, orient);
        if (!labels) continue;
        // `e` followed by the fusion: j removed too, the new triangle replaced by the fused
        // one (same corners; none when it would separate a label from itself).
        Edit both;
        both.killed = e.killed;
        both.killed.push_back(j);
        for (std::size_t k = 0; k < e.added.size(); ++k)
          if (k != i || labels->first != labels->second) both.added.push_back(e.added[k]);
        if (drops_contour_vertex(both) || uncovers_contour_edge(both)) return true;
      }
    }
    return false;
  }

  /// The third run's rule (round_exact_mesh()): whether applying `e` raises the number of
  /// decided violations of the winding rule (meshing::winding_violations; those it cannot
  /// decide, kWindingUndecided, e.g. where triangles still intersect, are not counted).
  /// Stress seed 9291: a thin layer of label 3 (~1.8e-17 mm) between two near-coincident
  /// section planes, capped by two other planes at a contour vertex whose double is 1 ulp
  /// from another vertex; the insertion of that vertex into a triangle of the layer's
  /// bottom (4e-18 mm from its plane) repaired an intersecting pair and turned the layer's
  /// end inside out (label 3's winding number -1), a closed part whose removal would
  /// uncover an input contour edge. With the rule that insertion is refused and the pair
  /// is repaired otherwise. Two winding-rule evaluations per edit that passes the counts.
  bool adds_pocket(const Edit& e) {
    auto decided = [&] {
      std::size_t n = 0;
      for (const auto& [k, v] : pockets()) n += v.winding != meshing::kWindingUndecided;
      return n;
    };
    const std::size_t before = decided();
    for (int k : e.killed) alive_[std::size_t(k)] = 0;
    const std::size_t first_added = t_.size();
    for (const auto& [t, g] : e.added) add(t, g);
    const std::size_t after = decided();
    for (std::size_t i = first_added; i < t_.size(); ++i) alive_[i] = 0;  // taken back (they stay, dead)
    for (int k : e.killed) alive_[std::size_t(k)] = 1;
    return after > before;
  }

  /// Whether `e` leaves an input contour vertex without any triangle (a collapse onto it
  /// whose triangles all cancel, or a split that drops the triangles at it): the output
  /// must keep every contour vertex, so such an edit is never applied.
  bool drops_contour_vertex(const Edit& e) const {
    for (int k : e.killed)
      for (int x : t_[std::size_t(k)]) {
        if (!contour_[std::size_t(x)]) continue;
        bool kept = false;
        for (const auto& [t, g] : e.added) kept = kept || has(t, x);
        for (int j : alive_incident(x))
          kept = kept || std::find(e.killed.begin(), e.killed.end(), j) == e.killed.end();
        if (!kept) return true;
      }
    return false;
  }

  /// The input contour edges a vertex of a triangle killed by `e` is on.
  std::vector<int> touched_contour_edges(const Edit& e) const {
    std::vector<int> out;
    for (int k : e.killed)
      for (int x : t_[std::size_t(k)])
        for (int c : on_cedge_[std::size_t(x)])
          if (std::find(out.begin(), out.end(), c) == out.end()) out.push_back(c);
    return out;
  }

  /// Whether vertex w lies on contour edge c at the check's precision (as the walk judges
  /// "on the segment").
  bool on_contour_edge(int c, int w) const {
    const Point3& P = v_[std::size_t(cedge_[std::size_t(c)].a)];
    const Point3 d = v_[std::size_t(cedge_[std::size_t(c)].b)] - P;
    const double len = norm(d);
    const Point3 w0 = v_[std::size_t(w)] - P;
    const double t = len > 0 ? dot(w0, d) / len : 0;
    const Point3 off = len > 0 ? w0 - (t / len) * d : w0;
    return norm(off) <= ctol_ && t >= -ctol_ && t <= len + ctol_;
  }

  /// Whether contour edge c is covered by mesh edges after `e` (nothing applied yet): the
  /// validator's walk (meshing::walk_contour_edge) from its first end, at this check's
  /// precision, on the triangles the edit leaves and adds.
  bool covered_after(int c, const Edit& e) const {
    const ContourEdge& ce = cedge_[std::size_t(c)];
    if (ce.a == ce.b) return true;
    auto killed = [&](int j) { return std::find(e.killed.begin(), e.killed.end(), j) != e.killed.end(); };
    return meshing::walk_contour_edge(
               v_[std::size_t(ce.a)], v_[std::size_t(ce.b)], ctol_, {ce.a}, ce.b,
               [&](std::int32_t v) { return v_[std::size_t(v)]; },
               [&](std::int32_t v, std::vector<std::int32_t>& out) {
                 for (int j : alive_incident(v))
                   if (!killed(j))
                     for (int w : t_[std::size_t(j)]) out.push_back(w);
                 for (const auto& [t, g] : e.added)
                   if (has(t, v))
                     for (int w : t) out.push_back(w);
               })
        .covered;
  }

  /// Whether `e` leaves a covered input contour edge uncovered.
  bool uncovers_contour_edge(const Edit& e) const {
    for (int c : touched_contour_edges(e))
      if (cedge_[std::size_t(c)].covered && !covered_after(c, e)) return true;
    return false;
  }

  std::vector<int> alive_incident(int x) const {
    std::vector<int> out;
    for (int t : inc_[std::size_t(x)])
      if (alive_[std::size_t(t)]) out.push_back(t);
    return out;
  }
  static bool has(const Tri& t, int x) { return t[0] == x || t[1] == x || t[2] == x; }
  /// 0: s and t have different corners; +1: the same corners in the same cyclic order; -1:
  /// the same corners reversed (corners are distinct).
  static int same_corners(const Tri& s, const Tri& t) {
    std::array<int, 3> a{s[0], s[1], s[2]}, b{t[0], t[1], t[2]};
    std::sort(a.begin(), a.end());
    std::sort(b.begin(), b.end());
    if (a != b) return 0;
    const bool same = (s[0] == t[0] && s[1] == t[1]) || (s[0] == t[1] && s[1] == t[2]) || (s[0] == t[2] && s[1] == t[0]);
    return same ? 1 : -1;
  }

  // ---- candidate operations ----

  /// Flip of edge (a, b) of triangle k with the triangle of the same group across it.
  std::optional<Edit> flip(int k, int e) const {
    const Tri& t = t_[std::size_t(k)];
    const int a = t[std::size_t(e)], b = t[std::size_t((e + 1) % 3)], c = t[std::size_t((e + 2) % 3)];
    const int g = group_[std::size_t(k)];
    int o = -1;
    for (int j : alive_incident(a)) {
      const Tri& s = t_[std::size_t(j)];
      if (j == k || group_[std::size_t(j)] != g) continue;
      for (int f = 0; f < 3; ++f)
        if (s[std::size_t(f)] == b && s[std::size_t((f + 1) % 3)] == a) o = j;
    }
    if (o < 0) return std::nullopt;  // group boundary: not flippable
    int d = -1;
    for (int x : t_[std::size_t(o)])
      if (x != a && x != b) d = x;
    if (d < 0 || d == c) return std::nullopt;
    for (int j : alive_incident(c))  // the new edge must not exist yet
      if (has(t_[std::size_t(j)], d)) return std::nullopt;
    Edit ed;
    ed.killed = {k, o};
    ed.added = {{Tri{c, a, d}, g}, {Tri{d, b, c}, g}};
    ed.cost = 0;
    ed.kind = 0;
    return ed;
  }

  /// Insertion of vertex x into edge {a, b}: every triangle on the edge is split at x (the
  /// one that has x as a corner vanishes). Balanced on every label surface.
  std::optional<Edit> insert_into_edge(int x, int a, int b) const {
    if (x == a || x == b) return std::nullopt;
    Edit ed;
    for (int j : alive_incident(a)) {
      const Tri& s = t_[std::size_t(j)];
      if (!has(s, b)) continue;
      ed.killed.push_back(j);
      if (has(s, x)) continue;
      // s = (a, b, y) up to rotation and orientation: replace the edge by the path through x.
      for (int f = 0; f < 3; ++f) {
        const int p = s[std::size_t(f)], q = s[std::size_t((f + 1) % 3)], y = s[std::size_t((f + 2) % 3)];
        if ((p == a && q == b) || (p == b && q == a)) {
          ed.added.push_back({Tri{p, x, y}, group_[std::size_t(j)]});
          ed.added.push_back({Tri{x, q, y}, group_[std::size_t(j)]});
        }
      }
    }
    if (ed.killed.empty()) return std::nullopt;
    ed.cost = CGAL::squared_distance(kp_[std::size_t(x)], K::Line_3(kp_[std::size_t(a)], kp_[std::size_t(b)]));
    ed.kind = 1;
    return ed;
  }

  /// Insertion of vertex x into triangle k (split in three).
  std::optional<Edit> insert_into_face(int x, int k) const {
    const Tri& t = t_[std::size_t(k)];
    if (has(t, x)) return std::nullopt;
    const int g = group_[std::size_t(k)];
    Edit ed;
    ed.killed = {k};
    ed.added = {{Tri{t[0], t[1], x}, g}, {Tri{t[1], t[2], x}, g}, {Tri{t[2], t[0], x}, g}};
    ed.cost = CGAL::squared_distance(kp_[std::size_t(x)], *gm_[std::size_t(g)].plane);
    ed.kind = 2;
    return ed;
  }

  /// Collapse of x onto y: triangles with both vanish, the others use y for x; two
  /// triangles that then cancel on every label surface (same corners, opposite sides) go.
  std::optional<Edit> collapse(int x, int y) const {
    std::optional<Edit> ed = collapse_onto({x}, y);
    if (ed) ed->cost = CGAL::squared_distance(kp_[std::size_t(x)], kp_[std::size_t(y)]);
    return ed;
  }

  /// Collapse of the vertices `xs` onto y (collapse() for one vertex; a cluster, clusters()).
  /// Triangles with two corners in xs + {y} vanish; cost and kind: 3 (the caller sets the
  /// cost).
  std::optional<Edit> collapse_onto(const std::vector<int>& xs, int y) const {
    // An input contour vertex must stay a mesh vertex (the output interpolates the
    // contours as given): it may be collapsed onto only if it is y.
    for (int x : xs)
      if (x == y || contour_[std::size_t(x)]) return std::nullopt;
    auto in_xs = [&](int z) { return std::find(xs.begin(), xs.end(), z) != xs.end(); };
    Edit ed;
    std::vector<std::pair<Tri, int>> moved;
    for (int x : xs)
      for (int j : alive_incident(x)) {
        if (std::find(ed.killed.begin(), ed.killed.end(), j) != ed.killed.end()) continue;
        ed.killed.push_back(j);
        Tri n = t_[std::size_t(j)];
        for (auto& z : n)
          if (in_xs(z)) z = y;
        if (n[0] == n[1] || n[1] == n[2] || n[0] == n[2]) continue;
        moved.push_back({n, group_[std::size_t(j)]});
      }
    if (ed.killed.empty()) return std::nullopt;
    // Cancelling pairs among the moved triangles and the triangles already at y.
    std::vector<int> at_y = alive_incident(y);
    std::vector<char> gone(moved.size(), 0);
    auto cancels = [&](const Tri& s, int gs, const Tri& t, int gt) {
      const int c = same_corners(s, t);
      if (c == 0) return false;
      const GroupMeta &A = gm_[std::size_t(gs)], &B = gm_[std::size_t(gt)];
      return c > 0 ? (A.front == B.back && A.back == B.front) : (A.front == B.front && A.back == B.back);
    };
    for (std::size_t i = 0; i < moved.size(); ++i) {
      if (gone[i]) continue;
      for (std::size_t j = i + 1; j < moved.size() && !gone[i]; ++j)
        if (!gone[j] && cancels(moved[i].first, moved[i].second, moved[j].first, moved[j].second))
          gone[i] = gone[j] = 1;
      for (int k : at_y) {
        if (gone[i]) break;
        if (std::find(ed.killed.begin(), ed.killed.end(), k) != ed.killed.end()) continue;
        if (cancels(moved[i].first, moved[i].second, t_[std::size_t(k)], group_[std::size_t(k)])) {
          gone[i] = 1;
          ed.killed.push_back(k);
        }
      }
    }
    for (std::size_t i = 0; i < moved.size(); ++i)
      if (!gone[i]) ed.added.push_back(moved[i]);
    ed.kind = 3;
    return ed;
  }

  /// Cluster collapses around the defective triangles `ks`: the mesh edges among their
  /// vertices and the vertices' 1-ring, by increasing exact length (ties by vertex ids),
  /// joined one by one (single linkage); every cluster of three or more vertices that
  /// contains a vertex of `ks` and appears on the way is collapsed onto each of its members
  /// in turn (cost: the longest edge joined so far). A group of exact vertices closer
  /// together than the doubles can hold (two pairs of near-coincident planes crossing: four
  /// points ~1e-16 apart, on distinct doubles whose order the rounding changed) becomes one
  /// vertex, like identical doubles do, where no single collapse lowers the count. The
  /// candidates are tried only after every other edit failed (kind 5).
  std::vector<Edit> clusters(const std::vector<int>& ks) const {
    std::set<int> seeds, near;
    for (int k : ks)
      for (int x : t_[std::size_t(k)]) seeds.insert(x);
    for (int x : seeds)
      for (int j : alive_incident(x))
        for (int w : t_[std::size_t(j)]) near.insert(w);
    std::set<std::pair<int, int>> edges;
    for (int x : near)
      for (int j : alive_incident(x)) {
        const Tri& t = t_[std::size_t(j)];
        for (int e = 0; e < 3; ++e) {
          const int a = t[std::size_t(e)], b = t[std::size_t((e + 1) % 3)];
          if (near.count(a) && near.count(b)) edges.insert({std::min(a, b), std::max(a, b)});
        }
      }
    std::vector<std::pair<FT, std::pair<int, int>>> by_length;
    for (const auto& e : edges)
      by_length.push_back({CGAL::squared_distance(kp_[std::size_t(e.first)], kp_[std::size_t(e.second)]), e});
    std::stable_sort(by_length.begin(), by_length.end(),
                     [](const auto& a, const auto& b) { return CGAL::compare(a.first, b.first) == CGAL::SMALLER; });
    std::map<int, std::vector<int>> members;  // root -> sorted members
    std::map<int, int> root;
    for (int x : near) root[x] = x, members[x] = {x};
    std::vector<Edit> out;
    std::set<std::vector<int>> seen;
    constexpr std::size_t kMaxCluster = 8;  // search bound (not a geometric threshold)
    for (const auto& [len, e] : by_length) {
      int ra = root[e.first], rb = root[e.second];
      if (ra == rb) continue;
      if (members[ra].size() + members[rb].size() > kMaxCluster) continue;
      if (ra > rb) std::swap(ra, rb);
      for (int x : members[rb]) root[x] = ra, members[ra].push_back(x);
      members.erase(rb);
      std::vector<int>& c = members[ra];
      std::sort(c.begin(), c.end());
      if (c.size() < 3 || !seen.insert(c).second) continue;
      if (std::none_of(c.begin(), c.end(), [&](int x) { return seeds.count(x) > 0; })) continue;
      for (int y : c) {
        std::vector<int> xs;
        for (int x : c)
          if (x != y) xs.push_back(x);
        std::optional<Edit> ed = collapse_onto(xs, y);
        if (!ed) continue;
        ed->cost = len;
        ed->kind = 5;
        out.push_back(std::move(*ed));
      }
    }
    return out;
  }

  /// Fusion of a flat pocket: triangles k1 and k2 on the same three vertices (either
  /// orientation) are, seen along k1's normal, the crossings b1 -> f1 and b2 -> f2 (k2's
  /// labels swapped when it is reversed). When one label L lies between them (f1 = b2: L
  /// above k1 and below k2; or f2 = b1), they are the two faces of a part of L thinner than
  /// the doubles can hold (the exact partition's layer ~1e-14 mm thick where three section
  /// planes' contour vertices on their common lines differ by that much: orthogonal
  /// phantom with 10 or 14 segments). They become one triangle from the label below the
  /// layer to the label above it (none if those are one label), on k1's plane and
  /// orientation: L loses a part of zero volume on the doubles; its neighbours keep their
  /// surfaces.
  std::optional<Edit> fuse(int k1, int k2) const {
    const Tri& s = t_[std::size_t(k1)];
    const int orient = same_corners(s, t_[std::size_t(k2)]);
    if (orient == 0) return std::nullopt;
    const std::optional<std::pair<std::int32_t, std::int32_t>> labels =
        fused_labels(group_[std::size_t(k1)], group_[std::size_t(k2)], orient);
    if (!labels) return std::nullopt;
    const auto [back, front] = *labels;
    const GroupMeta& G1 = gm_[std::size_t(group_[std::size_t(k1)])];
    Edit ed;
    ed.killed = {k1, k2};
    if (front != back) ed.added.push_back({s, group_with(G1.plane, front, back, G1.owner)});
    ed.cost = 0;
    ed.kind = 4;
    return ed;
  }

  /// For two triangles on the same corners, of groups g1 and g2 (orient: same_corners() of
  /// the first against the second): the labels (back, front) of the one triangle their
  /// fusion leaves (fuse(), on the first's plane and orientation), or nothing when no label
  /// lies between them.
  std::optional<std::pair<std::int32_t, std::int32_t>> fused_labels(int g1, int g2, int orient) const {
    const GroupMeta &G1 = gm_[std::size_t(g1)], &G2 = gm_[std::size_t(g2)];
    const std::int32_t b1 = G1.back, f1 = G1.front;
    const std::int32_t b2 = orient > 0 ? G2.back : G2.front, f2 = orient > 0 ? G2.front : G2.back;
    if (f1 == b2) return std::make_pair(b1, f2);  // L = f1 between: b1 -> L -> f2
    if (f2 == b1) return std::make_pair(b2, f1);  // L = b1 between: b2 -> L -> f1
    return std::nullopt;
  }

  /// Whether a violation is a deficit (the label covered fewer times than it should be in
  /// front of the triangle: inside an inverted shell of it).
  static bool inverted(const meshing::WindingViolation& v) { return v.winding < v.expected; }

  /// Removal of a closed shell (inverted pockets): the smallest set of alive triangles with
  /// k's labels (back and front) that contains k and is closed by itself (every edge of it
  /// used once in each direction), found by a depth-first search over the triangles across
  /// its open edges (canonical order, at most kMaxShell triangles). Such a set is a closed
  /// surface of both labels on its own; where the winding rule finds the region inside it
  /// inverted (the exact partition's thin part of the label, which the doubles turned inside
  /// out: stress seed 1036, a flat pentagon triangulated once on each of two planes ~3e-17
  /// apart), removing it leaves every surface closed and takes away a part of no label.
  /// Kind 6; tried only by the pocket repair, when the violations fall.
  std::optional<Edit> shell(int k) const {
    const int g0 = group_[std::size_t(k)];
    const std::int32_t front = gm_[std::size_t(g0)].front, back = gm_[std::size_t(g0)].back;
    const std::vector<std::vector<int>> sets = closed_sets(k, [&](int j) {
      const GroupMeta& G = gm_[std::size_t(group_[std::size_t(j)])];
      return G.front == front && G.back == back ? 1 : 0;
    }, 1);
    if (sets.empty()) return std::nullopt;
    Edit ed;
    ed.killed = sets.front();
    ed.cost = 0;
    ed.kind = 6;
    return ed;
  }

  /// The first `count` sets of alive triangles (depth-first, canonical order, at most
  /// kMaxShell triangles each) that contain k and are closed by themselves when each
  /// triangle j is taken with orientation side(j) (+1 as it is, -1 reversed; 0: not allowed;
  /// side(k) must be +1): every edge used once in each direction. The search goes across
  /// the open edges.
  std::vector<std::vector<int>> closed_sets(int k, const std::function<int(int)>& side, std::size_t count,
                                            std::size_t max_size = kMaxShell) const {
    std::vector<std::vector<int>> found;
    std::vector<int> set{k};
    std::map<std::pair<int, int>, int> open;  // directed edge -> count (+1 used, -1 reverse used)
    // The corners of j in the orientation side(j).
    auto oriented = [&](int j, int s) {
      const Tri& t = t_[std::size_t(j)];
      return s > 0 ? t : Tri{t[0], t[2], t[1]};
    };
    auto use = [&](int j, int s, int sign) {
      const Tri t = oriented(j, s);
      for (int e = 0; e < 3; ++e) {
        const int a = t[std::size_t(e)], b = t[std::size_t((e + 1) % 3)];
        auto key = a < b ? std::make_pair(a, b) : std::make_pair(b, a);
        int& c = open[key];
        c += (a < b ? 1 : -1) * sign;
        if (c == 0) open.erase(key);
      }
    };
    use(k, 1, 1);
    int budget = 4096;  // search steps (a bound on the search, not on the geometry)
    std::function<bool()> dfs = [&]() -> bool {  // true: enough found
      if (open.empty()) {
        found.push_back(set);
        return found.size() >= count;
      }
      if (set.size() >= max_size || --budget < 0) return false;
      const auto [key, c] = *open.begin();
      if (c != 1 && c != -1) return false;
      // The edge is used a -> b; a triangle closing it uses b -> a.
      const int a = c > 0 ? key.first : key.second, b = c > 0 ? key.second : key.first;
      std::vector<std::pair<int, int>> next;  // (triangle, side)
      for (int j : alive_incident(a)) {
        if (std::find(set.begin(), set.end(), j) != set.end()) continue;
        const int s = side(j);
        if (s == 0) continue;
        const Tri t = oriented(j, s);
        for (int e = 0; e < 3; ++e)
          if (t[std::size_t(e)] == b && t[std::size_t((e + 1) % 3)] == a) next.emplace_back(j, s);
      }
      std::sort(next.begin(), next.end());
      for (const auto& [j, s] : next) {
        set.push_back(j);
        use(j, s, 1);
        if (dfs()) return true;
        use(j, s, -1);
        set.pop_back();
      }
      return false;
    };
    dfs();
    return found;
  }

  /// Hand-over of a thin part of label X to a neighbour (the pocket repair's last edit, for
  /// an overlap: two labels covering one place, e.g. label 1's winding number 1 in front of
  /// a 0 | 2 triangle). The part is a set of alive triangles with X on one side that contains
  /// k and is closed by itself as X's surface (closed_sets(); X is k's back or front label,
  /// background 0 included: the winding rule does not count 0, so an inverted layer of 0
  /// between labels 1 and 2 shows as 1 and 2 overlapping). For each label P on the other
  /// side of its triangles (increasing), one edit gives the part to P: its triangles facing
  /// P vanish, the others get P for X (same corners, same plane). Every surface stays closed:
  /// X loses a closed surface, P's changes by one (the part's, as X's), the other labels'
  /// are unchanged. Stress seed 2035 (docs/core.md, rounding): a layer of 0 between a 1 | 0
  /// and a 0 | 2 sheet, inverted by the doubles. Kind 7, cost 0; tried only once every
  /// other pocket edit failed everywhere, when the violations fall.
  std::vector<Edit> hand_overs(int k) const {
    std::vector<Edit> out;
    for (const ThinPart& part : thin_parts(k)) {
      // A part between two labels at least: a closed set facing one label only is that
      // label's surface (e.g. a whole component of it in X), not a part of X between others.
      if (part.others.size() < 2) continue;
      for (const std::int32_t p : part.others) {
        Edit ed;
        ed.killed = part.set;
        for (int j : part.set) {
          const GroupMeta& G = gm_[std::size_t(group_[std::size_t(j)])];
          const std::int32_t front = G.front == part.x ? p : G.front, back = G.back == part.x ? p : G.back;
          if (front != back) ed.added.push_back({t_[std::size_t(j)], group_with(G.plane, front, back, G.owner)});
        }
        ed.cost = 0;
        ed.kind = 7;
        out.push_back(std::move(ed));
      }
    }
    return out;
  }

  /// A thin part of hand_overs() and reversals(): label X (k's back or front label), a set of
  /// alive triangles with X on one side that contains k and is closed by itself as X's
  /// surface (closed_sets()), and the labels on the other side of its triangles.
  struct ThinPart {
    std::int32_t x;
    std::vector<int> set;
    std::set<std::int32_t> others;
  };
  /// The thin parts through k: X = k's back label, then its front label; per X the sets in
  /// closed_sets()' order.
  std::vector<ThinPart> thin_parts(int k) const {
    std::vector<ThinPart> out;
    const GroupMeta& G0 = gm_[std::size_t(group_[std::size_t(k)])];
    for (const std::int32_t x : {G0.back, G0.front}) {
      // X's surface: a triangle with X behind as it is, with X in front reversed.
      auto side_of = [&](int j) {
        const GroupMeta& G = gm_[std::size_t(group_[std::size_t(j)])];
        return G.back == x ? 1 : G.front == x ? -1 : 0;
      };
      const int sk = side_of(k);
      for (std::vector<int>& set : closed_sets(k, [&](int j) { return side_of(j) * sk; }, kMaxParts, kMaxPart)) {
        std::set<std::int32_t> others;
        for (int j : set) {
          const GroupMeta& G = gm_[std::size_t(group_[std::size_t(j)])];
          others.insert(G.back == x ? G.front : G.back);
        }
        out.push_back({x, std::move(set), std::move(others)});
      }
    }
    return out;
  }

  /// Reversal of a thin part of label X turned inside out (the fourth run's last pocket
  /// edit, after the hand-overs): a closed set of alive triangles with X on one side that
  /// contains k and is closed by itself as X's surface (closed_sets(), as hand_overs() finds
  /// them) and faces one label P only, the set hand_overs() skips. Its triangles get X and P
  /// swapped (same corners, same plane): X's and P's surfaces change by that closed surface
  /// reversed, so every surface stays closed, and no vertex or edge moves, so every contour
  /// vertex and contour edge keeps its carriers. Where the rounding turned the part inside
  /// out (X's winding number 0 inside it where its labels say 1), the reversal puts it right
  /// side out; where it is a sound part of X, the violations rise and the edit is refused.
  /// Stress seed 14748 (docs/core.md, Known failures, fixed): two parts of label 3 (6 and 4
  /// triangles) between two near-coincident section planes (~1e-16 mm apart), facing label
  /// 0 only, whose rims carry input contour edges, so that neither removing them nor handing
  /// them over is allowed. Kind 8, cost 0.
  std::vector<Edit> reversals(int k) const {
    std::vector<Edit> out;
    for (const ThinPart& part : thin_parts(k)) {
      if (part.others.size() != 1) continue;
      Edit ed;
      ed.killed = part.set;
      for (int j : part.set) {
        const GroupMeta& G = gm_[std::size_t(group_[std::size_t(j)])];
        ed.added.push_back({t_[std::size_t(j)], group_with(G.plane, G.back, G.front, G.owner)});  // X and P swapped
      }
      ed.cost = 0;
      ed.kind = 8;
      out.push_back(std::move(ed));
    }
    return out;
  }

  /// Candidate edits for the defective triangles `ks` (one bad triangle, or a pair).
  std::vector<Edit> candidates(const std::vector<int>& ks, bool extended = false) const {
    std::vector<Edit> out;
    auto push = [&](std::optional<Edit> e) {
      if (e) out.push_back(std::move(*e));
    };
    std::set<int> verts;
    for (int k : ks)
      for (int x : t_[std::size_t(k)]) verts.insert(x);
    for (int k : ks) {
      const Tri& t = t_[std::size_t(k)];
      for (int e = 0; e < 3; ++e) push(flip(k, e));
      for (int e = 0; e < 3; ++e) {
        const int a = t[std::size_t(e)], b = t[std::size_t((e + 1) % 3)];
        for (int x : verts) push(insert_into_edge(x, a, b));
      }
      if (ks.size() > 1)
        for (int x : verts) push(insert_into_face(x, k));
    }
    for (auto i = verts.begin(); i != verts.end(); ++i)
      for (auto j = std::next(i); j != verts.end(); ++j) {
        push(collapse(*i, *j));
        push(collapse(*j, *i));
      }
    std::stable_sort(out.begin(), out.end(), [](const Edit& a, const Edit& b) {
      const CGAL::Comparison_result c = CGAL::compare(a.cost, b.cost);
      return c != CGAL::EQUAL ? c == CGAL::SMALLER : a.kind < b.kind;
    });
    // Last: a flat pocket's fusion removes a (zero-volume) part of a label, so every edit
    // that keeps the labels' parts is tried first.
    if (ks.size() == 2) push(fuse(ks[0], ks[1]));
    if (extended)
      for (Edit& e : clusters(ks)) out.push_back(std::move(e));
    return out;
  }

  /// One pass over the defects found at its start; returns whether anything was repaired.
  /// `extended`: with the cluster collapses among the candidates, and each candidate that
  /// does not lower the count by itself tried as a trial (trial()).
  /// With `insertion_trials_` (the second run, round_exact_mesh()): before a collapse (kind
  /// 3), each cheaper edge insertion (kind 1) that failed as a single edit is tried as a
  /// trial (trial(): the insertion applied, then the defects among the triangles it made
  /// repaired by single edits), kept only when the count fell and none of the triangles made
  /// is left defective. An insertion moves its vertex by its distance from the edge, a
  /// collapse by the edge's length, dragging every triangle of the vertex along.
  /// Stress seed 2573: the sliver (34, 40, 103) of a wall, flipped on the doubles, whose
  /// vertex 40 lies 2e-17 mm from 34-103, was repaired by the collapse of 40 onto 103 (0.215
  /// mm; 40's triangles lie on five planes), which made a flat tetrahedron, inside out, that
  /// no edit could remove without uncovering two input contour edges; the insertion of 40
  /// into 34-103 and two flips repair the sliver in place.
  bool repair_pass(const Defects& d, bool extended = false) {
    std::vector<std::vector<int>> work;
    for (int k : d.bad) work.push_back({k});
    for (const auto& [a, b] : d.pairs) work.push_back({a, b});
    bool any = false;
    for (const auto& ks : work) {
      bool stale = false;
      for (int k : ks) stale |= !alive_[std::size_t(k)];
      if (stale) continue;  // changed by an earlier repair: seen again next pass
      const std::vector<Edit> edits = candidates(ks, extended);
      std::vector<const Edit*> insertions;  // failed single edge insertions, by cost, not yet trialled
      for (const Edit& e : edits) {
        bool done = false;
        if (insertion_trials_ && !extended && e.kind == 3) {
          for (const Edit* f : insertions) {
            const std::size_t first = t_.size();
            done = f->cost < e.cost &&
                   trial(*f, [&](long delta) { return delta < 0 && defects_since(first).empty(); });
            if (done) break;
          }
          insertions.clear();
        }
        if (done || try_edit(e) || (extended && trial(e, [](long delta) { return delta < 0; }))) {
          any = true;
          break;
        }
        if (insertion_trials_ && !extended && e.kind == 1) insertions.push_back(&e);
      }
    }
    return any;
  }

  /// A trial of edit `e` where no single edit helps: `e` is applied whatever it does to the
  /// exact defect count (the contour rules still hold), then the defects among the triangles
  /// made since are repaired by single edits that lower the count (with the fusion of the
  /// coincident pairs `e` may make), up to kTrialSteps of them. The whole sequence is kept
  /// when `accept(delta)` holds for its total change of the exact defect count (every edit's
  /// count covers all it touches, so the sum is the change of the global count), else it is
  /// undone; the repairs may not put back a triangle `e` removed. E.g. stress seeds 44, 122
  /// and 652 (docs/core.md, rounding); in the pocket repair, the collapse of a 1-ulp edge
  /// that leaves an inverted shell to remove (seed 1036).
  bool trial(const Edit& e, const std::function<bool(long)>& accept) {
    const std::vector<char> alive = alive_;
    const std::vector<std::vector<int>> on_cedge = on_cedge_;
    const RoundingReport report = rr_;
    const std::size_t first = t_.size();
    std::vector<std::pair<Tri, int>> undone;  // what `e` removes: the repairs may not put it back
    for (int k : e.killed) undone.emplace_back(t_[std::size_t(k)], group_[std::size_t(k)]);
    if (!try_edit(e, {}, /*force=*/true)) return false;
    long delta = last_delta_;
    for (int step = 0; step < kTrialSteps; ++step) {
      bool any = false;
      for (const std::vector<int>& w : defects_since(first)) {
        bool stale = false;
        for (int k : w) stale |= !alive_[std::size_t(k)];
        if (stale) continue;
        for (const Edit& f : candidates(w))
          if (!undoes(f, undone) && try_edit(f)) {
            delta += last_delta_;
            any = true;
            break;
          }
        if (any) break;
      }
      if (!any) break;
    }
    if (accept(delta)) return true;
    alive_ = alive;
    alive_.resize(t_.size(), 0);
    on_cedge_ = on_cedge;
    rr_ = report;
    return false;
  }

  /// Whether `f` adds back one of the triangles `undone` (same corners, orientation, group).
  static bool undoes(const Edit& f, const std::vector<std::pair<Tri, int>>& undone) {
    for (const auto& [t, g] : f.added)
      for (const auto& [u, h] : undone)
        if (g == h && same_corners(t, u) == 1) return true;
    return false;
  }

  /// The defects (as repair_pass meets them) among the alive triangles from `first` on:
  /// each one not positive on the doubles, and each pair of one of them with an alive
  /// triangle it intersects.
  std::vector<std::vector<int>> defects_since(std::size_t first) const {
    std::vector<std::vector<int>> work;
    CGAL::Bbox_3 region;  // one linear scan for all of them, like try_edit's
    for (std::size_t i = first; i < t_.size(); ++i)
      if (alive_[i]) region += box_[i];
    std::vector<int> near;
    for (std::size_t j = 0; j < t_.size(); ++j)
      if (alive_[j] && CGAL::do_overlap(box_[j], region)) near.push_back(int(j));
    for (std::size_t i = first; i < t_.size(); ++i) {
      if (!alive_[i]) continue;
      const int k = int(i);
      if (sign_of(t_[i], group_[i]) != CGAL::POSITIVE) work.push_back({k});
      std::vector<Tri> tris{t_[i]};
      std::vector<int> ids{k};
      for (int j : near)
        if (j != k && CGAL::do_overlap(box_[std::size_t(j)], box_[i])) {
          tris.push_back(t_[std::size_t(j)]);
          ids.push_back(j);
        }
      for (const auto& [a, b] : pairs_of(tris))
        if (a == 0 || b == 0) {
          const int o = ids[a == 0 ? b : a];
          if (std::find(work.begin(), work.end(), std::vector<int>{o, k}) == work.end()) work.push_back({k, o});
        }
    }
    return work;
  }

  /// The alive triangles as an interface mesh over all of v_ (ids: mesh triangle -> t_).
  meshing::InterfaceMesh alive_mesh(std::vector<int>& ids) const {
    meshing::InterfaceMesh m;
    m.vertices = v_;
    ids.clear();
    for (std::size_t i = 0; i < t_.size(); ++i) {
      if (!alive_[i]) continue;
      const GroupMeta& g = gm_[std::size_t(group_[i])];
      m.triangles.push_back(t_[i]);
      m.label_front.push_back(g.front);
      m.label_back.push_back(g.back);
      ids.push_back(int(i));
    }
    return m;
  }

  /// The winding rule's violations on the alive triangles (the validator's rule,
  /// meshing::winding_violations): (t_ index, violation).
  std::vector<std::pair<int, meshing::WindingViolation>> pockets() const {
    std::vector<int> ids;
    const meshing::InterfaceMesh m = alive_mesh(ids);
    std::vector<std::pair<int, meshing::WindingViolation>> out;
    for (const meshing::WindingViolation& v : meshing::winding_violations(m, meshing::labels_in(m)))
      out.emplace_back(ids[v.triangle], v);
    return out;
  }

  /// Inverted pockets (docs/core.md "Known failures"): where the exact partition has a
  /// pocket thinner than the doubles hold, rounding can turn it inside out with no triangle
  /// flipped against its own plane and none intersecting; the winding rule sees it. The
  /// candidates of the violating triangles that share a vertex with the first one are tried
  /// (by increasing geometric change, e.g. the collapse of a pocket's 1e-15 edge, after
  /// which its faces cancel); an edit is kept when it adds no local defect and the number of
  /// violations drops. One edit per round, then the violations are recomputed (they are
  /// global). What is left is reported. Returns whether anything was repaired.
  bool repair_pockets() {
    std::vector<std::pair<int, meshing::WindingViolation>> left = pockets();
    bool repaired = false;
    for (int round = 0; round < kMaxPasses && !left.empty(); ++round) {
      bool any = false;
      // Extended (only once no other candidate helps anywhere): the removal of an inverted
      // shell (shell()), the cluster collapses (clusters()), then trials of the candidates
      // (trial(): kept when the defect count did not rise and the violations fell, after a
      // shell removal if need be).
      // Last (level 2), once nothing else helps anywhere: the hand-over of a thin part of a
      // label to a neighbour (hand_overs(): overlaps); in the fourth run (level 3), once no
      // hand-over helps anywhere either, the reversal of a thin part (reversals()).
      for (int extended = 0; extended < (reversals_ ? 4 : 3) && !any; ++extended)
        for (std::size_t i = 0; i < left.size() && !any; ++i) {
          if (extended >= 2) {
            const std::size_t n = left.size();
            std::vector<std::pair<int, meshing::WindingViolation>> after;
            for (const Edit& e : extended == 2 ? hand_overs(left[i].first) : reversals(left[i].first))
              if (try_edit(e, [&] { after = pockets(); return after.size() < n; })) {
                any = true;
                break;
              }
            if (any) left = std::move(after);
            continue;
          }
          std::vector<int> ks{left[i].first};
          for (const auto& [k, v] : left)
            if (std::find(ks.begin(), ks.end(), k) == ks.end())
              for (int x : t_[std::size_t(k)])
                if (has(t_[std::size_t(left[i].first)], x)) {
                  ks.push_back(k);
                  break;
                }
          const std::size_t n = left.size();
          std::vector<std::pair<int, meshing::WindingViolation>> after;
          std::vector<Edit> edits = extended ? clusters(ks) : candidates(ks);
          if (extended)
            if (inverted(left[i].second))
              if (std::optional<Edit> sh = shell(left[i].first)) edits.insert(edits.begin(), std::move(*sh));
          for (const Edit& e : edits)
            if (try_edit(e, [&] { after = pockets(); return after.size() < n; })) {
              any = true;
              break;
            }
          if (extended && !any)
            for (const Edit& e : candidates(ks))
              if (trial(e, [&](long delta) {
                    if (delta > 0) return false;
                    after = pockets();
                    if (after.size() < n) return true;
                    // A closed shell around a violation the trial left (e.g. after the
                    // collapse of a 1-ulp edge that a contour edge runs along).
                    const auto mid = after;
                    for (const auto& [k, v] : mid)
                      if (std::optional<Edit> sh = inverted(v) ? shell(k) : std::nullopt)
                        if (try_edit(*sh, [&] { after = pockets(); return after.size() < n; })) return true;
                    return false;
                  })) {
                any = true;
                break;
              }
          if (any) left = std::move(after);
        }
      if (!any) break;
      repaired = true;
    }
    pockets_left_ = std::move(left);
    return repaired;
  }

  /// The output mesh; `d` = the defects of the current triangles (reported).
  meshing::InterfaceMesh finish(const Defects& d) {
    auto where = [&](int k) {
      std::ostringstream s;
      s.precision(17);
      const Point3& p = v_[std::size_t(t_[std::size_t(k)][0])];
      const GroupMeta& g = gm_[std::size_t(group_[std::size_t(k)])];
      s << "labels " << g.back << " and " << g.front << " at (" << p.x << ", " << p.y << ", " << p.z << ")";
      return s.str();
    };
    for (int k : d.bad)
      rr_.defects.push_back(std::string(sign_of(t_[std::size_t(k)], group_[std::size_t(k)]) == CGAL::ZERO ? "degenerate"
                                                                                                          : "flipped") +
                            " triangle after rounding between " + where(k));
    for (const auto& [a, b] : d.pairs)
      rr_.defects.push_back("triangles intersect after rounding: between " + where(a) + " and between " + where(b));
    for (const auto& [k, v] : pockets_left_)
      rr_.defects.push_back("inverted pocket after rounding: label " + std::to_string(v.label) + "'s winding number " +
                            std::to_string(v.winding) + " (not " + std::to_string(v.expected) +
                            ") in front of the triangle between " + where(k));
    // Alive triangles by group (then creation order); unused vertices dropped.
    std::vector<int> order;
    for (std::size_t i = 0; i < t_.size(); ++i)
      if (alive_[i]) order.push_back(int(i));
    std::stable_sort(order.begin(), order.end(), [&](int a, int b) {
      return rank_[std::size_t(group_[std::size_t(a)])] < rank_[std::size_t(group_[std::size_t(b)])];
    });
    meshing::InterfaceMesh m;
    std::vector<char> used(v_.size(), 0);
    for (int k : order)
      for (int x : t_[std::size_t(k)]) used[std::size_t(x)] = 1;
    std::vector<int> id(v_.size(), -1);
    for (std::size_t x = 0; x < v_.size(); ++x)
      if (used[x]) {
        id[x] = int(m.vertices.size());
        m.vertices.push_back(v_[x]);
      }
    for (int k : order) {
      Tri t = t_[std::size_t(k)];
      for (auto& x : t) x = id[std::size_t(x)];
      const GroupMeta& g = gm_[std::size_t(group_[std::size_t(k)])];
      m.triangles.push_back(t);
      m.label_front.push_back(g.front);
      m.label_back.push_back(g.back);
      m.owner.push_back(g.owner);
    }
    return m;
  }
};

}  // namespace

meshing::InterfaceMesh round_exact_mesh(const ExactMesh& em, RoundingReport& rr, int threads) {
  // The runs, in order; each later one starts (from the exact mesh) only while the best so
  // far leaves defects, and is kept when it leaves fewer. A mesh the first run repairs keeps
  // its output. 2nd: edge insertions tried as trials before collapses (repair_pass()); 3rd:
  // no single edit may add a violation of the winding rule (Repairer::adds_pocket()); 4th:
  // the 2nd's rule, no edit may make a flat pocket that no fusion can remove
  // (Repairer::makes_unfusable_pair()), and last among the pocket edits the reversal of an
  // inverted thin part (Repairer::reversals()).
  struct Rules {
    bool insertion_trials, pocket_guard, pair_guard, reversals;
  };
  constexpr Rules kRuns[] = {{false, false, false, false},
                             {true, false, false, false},
                             {false, true, false, false},
                             {true, false, true, true}};
  std::optional<RoundingReport> best_report;
  meshing::InterfaceMesh best;
  for (const Rules& r : kRuns) {
    if (best_report && best_report->defects.empty()) break;
    RoundingReport report = rr;
    meshing::InterfaceMesh out =
        Repairer(em, report, threads, r.insertion_trials, r.pocket_guard, r.pair_guard, r.reversals).run();
    if (!best_report || report.defects.size() < best_report->defects.size()) {
      best_report = std::move(report);
      best = std::move(out);
    }
  }
  rr = std::move(*best_report);
  return best;
}

}  // namespace xsect::core::internal
