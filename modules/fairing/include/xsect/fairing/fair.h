#pragma once
/// xsect::fairing — DESIGN.md §3 step 7 (paper §6.1): the exact reconstruction is
/// piecewise planar and jagged (spikes, flat caps, staircases between sections). Fairing
/// smooths the interface mesh as ONE non-manifold mesh, so an interface shared by two
/// labels moves once for both, under these constraints:
///  - a vertex on the known region of any section stays bit-identical (every input contour
///    is still interpolated);
///  - junction curves (edges with != 2 incident triangles, or where the label pair or the
///    box face changes) are smoothed as curves (1D Laplacian), their corners stay fixed;
///  - a vertex on a box face moves within that face plane (on a box edge: along the edge);
///  - no vertex changes its side of any section plane: a step that would cross planes slides
///    along them, and is halved, then undone, if it still would (exact side tests);
///  - no step may create a degenerate triangle or an improper intersection (self-
///    intersection or overlap of two labels): offending vertices get their step halved,
///    then undone (exact predicates on the double coordinates).
///  - accuracy: a free vertex never moves farther from the exact partition than the data
///    leave open (FairOptions::max_move_fraction), whatever the iteration count.
///  - remeshing (FairOptions::remesh, on by default): after smoothing, guarded collapses of
///    slivers' short edges and angle-raising flips inside interface patches; no fixed, corner,
///    curve or box-face vertex is moved or removed, no contour edge is flipped.
///  - opt-in target surface (FairOptions::target_sigma): after smoothing, free vertices move
///    along their normals onto the zero of the exact partition's Gaussian-smoothed label
///    indicators, under the same bound, volume correction and guard.
/// Plain types only; CGAL lives in src/.
#include <cstdint>
#include <string>
#include <vector>

#include "xsect/common/progress.h"
#include "xsect/meshing/interface_mesh.h"
#include "xsect/sections/section_set.h"

namespace xsect::fairing {

/// --fair none|light|full.
///  none:  the identity (the exact piecewise-planar reconstruction).
///  light: Taubin λ/μ smoothing on the mesh as it is, within the displacement bound
///         (the default of `xsect fair` and `xsect reconstruct`: no new vertices, cheap).
///  full:  rounder: the same rules with a 3× wider ball between sections
///         (max_move_fraction 3), caps closed off by data rounded (closed_cap_fraction 3)
///         and 60 pairs; open caps and parts seen once stay as in light, volumes are kept.
///         Closer to the truth than light on smooth objects cut by full planes (the
///         four-sphere sweep's oblique, parallel and orthogonal families, the CGAL liver),
///         farther on partial fans and on multi-organ label maps (docs/fairing.md, "full:
///         rounder"). Before session 13 (2026-12-14) full split long edges with light's
///         bound and 20 pairs (now `split_long_edges`: measured less accurate than light
///         and 3–17× slower).
enum class FairLevel { none, light, full };

/// "none" | "light" | "full" -> level. Throws InputError naming `field` otherwise.
FairLevel parse_fair_level(const std::string& name, const std::string& field = "--fair");
std::string to_string(FairLevel l);

struct FairOptions {
  FairLevel level = FairLevel::light;  ///< --fair; light by default (docs/fairing.md)
  /// --fair-iterations N: Taubin pairs (one λ step + one μ step). 0 = level default
  /// (light 10, full 60).
  int iterations = 0;
  double lambda = 0.5;   ///< Taubin shrink step (0 < λ < 1)
  double mu = -0.51;     ///< Taubin inflate step (μ < -λ; -0.51: volume within 5% on the test blocks)
  /// The μ step of a Taubin pair sees every fixed neighbour (contour vertex on a known region)
  /// where its own λ step would have put it (docs/fairing.md, "Fixed vertices in the Taubin
  /// pair"): the pair is then (I + μL)(I + λL) at every free vertex, as Taubin's filter needs.
  /// false: the fixed neighbour counts unmoved, which sets the surface's curvature to 0 at
  /// every contour in the pair's second-order term, and the smoothing converges toward the
  /// membrane spanning the contours (inside every convex part; the behaviour until
  /// 2026-12-14).
  bool fixed_virtual_step = true;
  /// --fair-split: before smoothing, split edges longer than split_factor × the input's median
  /// edge length (at most `split_passes` passes; an edge whose two endpoints are fixed is
  /// never split). Off by default (full did this before session 13).
  bool split_long_edges = false;
  double split_factor = 4.0 / 3.0;
  int split_passes = 3;
  /// A vertex whose step makes a triangle degenerate or intersecting is halved this many
  /// times, then left where it was for that step.
  int max_halvings = 4;
  /// Accuracy bound (docs/fairing.md, "Displacement bound"): a free vertex never ends
  /// farther from where the exact partition put it than the data leave open, whatever the
  /// iteration count. Between two sections that see its interface (label pair): at most
  /// max_move_fraction × its distance to the segment joining its nearest contour vertex to
  /// the nearest contour vertex on another section, + curvature_allowance × that segment's
  /// length (a staircase step or a spike may be smoothed away, a wall already straight
  /// between its contours stays). Beyond the last contour (caps toward the box or an empty
  /// section) or on an interface seen by one section at most: cap_move_fraction × its
  /// distance to the nearest known region of a section (the plane if wholly known); 0 by
  /// default: nothing in the data says where such an open cap ends, and moving caps was
  /// wrong for most cap vertices on the frog (docs/fairing.md). max_move_fraction = 0: no
  /// bound (pure Taubin). < 0 (the default): the level's, light 1, full 3.
  double max_move_fraction = -1.0;
  double curvature_allowance = 0.0;
  double cap_move_fraction = 0.0;
  /// Between sections, the allowed region is the ball on the diameter from the vertex to
  /// max_move_fraction of the way to its straight interpolation point c (qa + t (qb − qa)):
  /// it may move toward c, never away from both c and its exact-partition position, instead
  /// of anywhere within max_move_fraction × |p − c| (the default ball). Opt-in (docs/fairing.md).
  bool toward_interpolant = false;
  /// Caps closed off by data (docs/fairing.md, "Closed caps"): a cap vertex p whose ray from
  /// the last contour vertex q before it meets another section's known region beyond p within
  /// cap_reach × |p − q| of q lies where the label must end between two sections; it moves up
  /// to closed_cap_fraction × its distance to the nearest known region. -1: like any cap
  /// (cap_move_fraction). Opt-in: 1 rounds the flat caps of the shells, but the sagittal
  /// 3-label volume loses (docs/fairing.md).
  double closed_cap_fraction = -2;  ///< -2 (the default): the level's, light -1, full 3
  double cap_reach = 3;
  /// Volume keeping (docs/fairing.md, "Volume keeping"): every step gets the smallest extra
  /// displacement of the free surface vertices (least squares; not junction-curve, fixed or
  /// section-plane vertices; box-face vertices within their face) that gives each label != 0
  /// back its exact-partition volume to first order, and `volume_steps` correction-only
  /// steps follow the Taubin pairs. Umbrella steps shrink thin and convex parts by their
  /// curvature, not by anything the sections say (frog, 6 frames: labels 1 and 13 lost a
  /// third of their volume). On by default (with cap_move_fraction 0: better than the exact
  /// partition on every measured case but the 20-frame frog, docs/fairing.md).
  bool keep_volume = true;
  int volume_steps = 2;
  /// Target surface (docs/fairing.md "Target surface"; the measurement made a mesh
  /// step): the exact partition's label indicators smoothed with a Gaussian of σ =
  /// target_sigma mm (on a grid of target_spacing mm; 0: σ/2); after the Taubin pairs,
  /// `target_steps` steps move every free vertex of a single interface (a, b) along its
  /// normal onto the nearest zero of G*χ_a − G*χ_b where a and b are the two largest smoothed
  /// indicators (no zero within 3σ, or another label on top there: the vertex keeps its
  /// place — thin labels). The bound, the volume correction and the guard apply as to every
  /// step. 0: off.
  double target_sigma = 0;
  double target_spacing = 0;
  int target_steps = 4;
  /// With a target surface: a vertex of interface (a, b) where G*χ_a at σ behind it or G*χ_b
  /// at σ in front of it is below target_thin (a part thinner than ~1.5σ, as the exact
  /// partition has it) stays where it is in every step (thin labels: smoothing them only
  /// lost accuracy on the frog, docs/fairing.md). 0: no such gate.
  double target_thin = 0;
  /// Remeshing (docs/fairing.md "Remeshing"; `--fair-remesh on|off`, on by default), after
  /// the smoothing and target steps, before the volume-only steps:
  ///  1. short-edge collapses (collapse_*): the shortest edge (u, w) of a triangle whose
  ///     smallest angle is below collapse_below_deg; u (free, off every box face and
  ///     section plane, inside one patch) is removed, w keeps its position;
  ///  2. edge flips that raise the smaller minimum angle of the two triangles of an edge
  ///     inside one interface patch (two triangles, one label pair, one box face or none;
  ///     never a junction-curve edge, an edge between two vertices on a section's known
  ///     region — a contour edge may be one —, a box edge, a quad across a section plane;
  ///     a coplanar quad must be strictly convex);
  ///  3. (opt-in, relax_steps) tangential relaxation steps — a free vertex moves relax_factor
  ///     of the way to the area-weighted centroid of its triangles within its tangent plane,
  ///     a junction-curve vertex along its curve — bounded and guarded as the Taubin steps,
  ///     then 1–2 again.
  /// No fixed, corner, curve or box-face vertex is moved or removed; every batch of
  /// collapses or flips is checked by the validator's predicate and undone where it fails.
  /// Not for level none.
  bool remesh = true;
  int flip_passes = 8;            ///< flip passes per flip stage (each pass: independent flips)
  double flip_max_normal_deg = 5;  ///< flip only where both the old and the new pair bend less
  int relax_steps = 0;  ///< opt-in: 3 steps lowered the parallel phantom's Dice (docs/fairing.md)
  double relax_factor = 0.5;
  /// Short-edge collapses before each flip stage: the shortest edge of a triangle whose
  /// smallest angle is below collapse_below_deg, when one end is free (internal.h
  /// collapse_edges: guarded, bounded, link condition); 0: none. The removed vertex stays in
  /// FairingResult::mesh.vertices, referenced by no triangle (input indices are kept).
  double collapse_below_deg = 10;
  /// The displacement bound of a collapse: the new fan must come within the removed vertex
  /// u's allowed ball (radius r) + collapse_slack_fraction × |u − w| when the edge is shorter
  /// than collapse_short_fraction × the median edge length (+ 0 otherwise): a needle's tip
  /// lying in its neighbours' surface may go even where r = 0, a corner or crease cut off
  /// may not.
  double collapse_short_fraction = 1;
  double collapse_slack_fraction = 0.5;
  double collapse_max_normal_deg = 20;  ///< a collapse turns no replaced triangle more than this
  /// Also collapse and flip once before the smoothing (the umbrella steps then see the new
  /// neighbourhoods; the volume targets stay the exact partition's). On since 2026-12-14
  /// (docs/fairing.md "Fixed contour vertices and collapses before the smoothing"): the exact
  /// partition's slivers on crossing planes (the spikes between the fronts of two sections)
  /// collapsed after the smoothing cut the smoothed surface, and nothing smoothed it again
  /// (one sphere, orthogonal 32 segments: worse than exact in all three measures).
  bool remesh_before = true;
  /// --threads N: the guard's searches (meshing::SoupDefectIndex: per-triangle updates, pair
  /// loops, exact tests), the side rule's per-vertex loop, the remeshing's smallest angles,
  /// candidate flips and its guard's pair loops run on up to N threads of the pool; the
  /// result does not depend on it (docs/fairing.md "Threads").
  int threads = 1;
};

/// Per-vertex constraint, as decided by classify_vertices.
struct VertexConstraint {
  bool on_section = false;  ///< on the known region of a section: fixed exactly
  bool corner = false;      ///< end or branching point of junction curves: fixed
  bool on_curve = false;    ///< interior vertex of a junction curve: 1D Laplacian
  /// Bit k (k = 0..5: -x, +x, -y, +y, -z, +z) set when the vertex lies on that box face
  /// plane: the matching coordinate never changes.
  std::uint8_t box_faces = 0;
  bool fixed() const { return on_section || corner || box_faces_count() >= 3; }
  int box_faces_count() const {
    int c = 0;
    for (int k = 0; k < 6; ++k) c += (box_faces >> k) & 1;
    return c;
  }
};

/// Decides the constraint of every vertex of `m`. A vertex p (a double point, rounded from
/// an exact construction or taken from the input) is "on section Q" when the exact point
/// it was rounded from may lie on Q's plane inside Q's closed known region: the box
/// p ± ½ulp (per coordinate) meets the plane, and the in-plane square it projects into
/// meets the known region — both decided with exact (Epeck) arithmetic on the double
/// data. This is conservative: it may fix a vertex that is off the plane by < 1 ulp, never
/// frees one that is on it. The box is `sections.box`, or the mesh's bounding box when unset.
/// Cost: O(V·S) exact plane tests + O(E_K) per vertex that passes one (E_K = edges of the
/// known region).
std::vector<VertexConstraint> classify_vertices(const meshing::InterfaceMesh& m,
                                                const sections::SectionSet& sections);

/// Distribution of the smallest angle of each triangle (mesh quality), in degrees.
struct MinAngleStats {
  double min_deg = 0, p5_deg = 0, median_deg = 0;  ///< minimum, 5th percentile, median
  double below_10 = 0, below_30 = 0;               ///< fraction of triangles under 10° / 30°
};

/// Min-angle distribution of `m` (nearest-rank percentiles). All zero for no triangles.
/// O(T log T).
MinAngleStats min_angle_stats(const meshing::InterfaceMesh& m);

struct FairingStats {
  FairLevel level = FairLevel::none;
  int iterations = 0;                 ///< Taubin pairs run
  double lambda = 0, mu = 0;
  std::size_t vertices_in = 0, triangles_in = 0, vertices_out = 0, triangles_out = 0;
  std::size_t fixed_on_section = 0, fixed_corners = 0, curve_vertices = 0,
              box_face_vertices = 0, free_vertices = 0;
  std::size_t edges_split = 0;
  bool remesh = false;            ///< remeshing used (FairOptions::remesh)
  std::size_t edges_flipped = 0;  ///< flips kept (all flip stages)
  std::size_t flips_undone = 0;   ///< flips taken back by the validity guard
  std::size_t edges_collapsed = 0;   ///< collapses kept (vertices removed)
  std::size_t collapses_undone = 0;  ///< collapses taken back by the validity guard
  std::size_t steps_halved = 0;   ///< vertex steps halved by the validity guard
  std::size_t steps_undone = 0;   ///< vertex steps undone (after max_halvings)
  std::size_t nesting_blamed = 0;  ///< vertex steps halved or undone because a closed piece changed sides (nesting guard)
  std::size_t remesh_reverted = 0; ///< remeshing stages (or full's splits) taken back whole by the nesting guard
  double max_move_fraction = 0, curvature_allowance = 0, cap_move_fraction = 0;  ///< bound used
  std::size_t steps_bounded = 0;  ///< vertex steps shortened by the displacement bound
  bool keep_volume = false;       ///< volume correction used
  double target_sigma = 0, target_spacing = 0;  ///< target surface used (0: none)
  std::size_t target_grid_voxels = 0;  ///< voxels of the target surface's grid
  std::size_t target_moves = 0;   ///< vertex steps toward the target surface
  std::size_t target_missing = 0; ///< vertex steps with no target (no zero / other label on top)
  std::size_t thin_vertices = 0;  ///< vertices held by FairOptions::target_thin
  double max_volume_change = 0;   ///< max over labels of |volume after / before - 1|
  double max_move_mm = 0, mean_move_mm = 0;  ///< final displacement of input vertices
  double roughness_before = 0, roughness_after = 0;  ///< see roughness()
  MinAngleStats angles_before, angles_after;          ///< mesh quality
  double seconds_classify = 0, seconds_remesh = 0, seconds_smooth = 0, seconds_target = 0;
  double seconds_nesting = 0;  ///< the nesting guard (included in the remesh and smooth seconds)
  /// The last check (winding_rule_fallback): violations of the validator's winding rule found
  /// on the faired mesh, and whether the input mesh was returned instead.
  std::size_t winding_violations = 0;
  bool fell_back = false;
  double seconds_winding = 0;
};

struct FairingResult {
  /// Vertices 0..V-1 are the input vertices (maybe moved); a vertex removed by a collapse
  /// stays, referenced by no triangle.
  meshing::InterfaceMesh mesh;
  FairingStats stats;
};

/// The last check of fair_interface_mesh, a safety net behind the per-step guards: the
/// validator's winding rule (meshing::winding_violations: in front of every triangle, its
/// front label's surface winds once, every other label's not at all) on `faired`. The step
/// guards see intersections and a closed piece changing sides of its own label's surface;
/// should a step still carry a closed piece of one label through another label's surface
/// (no case known), the rule breaks and `faired` is replaced by `input`. Returns the number of
/// violations found (0: `faired` kept). Undecided samples (a degenerate triangle) are not
/// counted: the validator reports those by themselves.
/// Cost: O(T log T) plus the rays' candidate pairs (~0.1 s at 300,000 triangles).
std::size_t winding_rule_fallback(const meshing::InterfaceMesh& input, meshing::InterfaceMesh& faired);

/// Fairs `m` (DESIGN.md §3 step 7, see the file comment).
/// @param sections_used  the sections the mesh interpolates, with the box actually used
///                       (the reconstruct output's sections.json)
/// \pre `m` is valid (eval::validate_interface_mesh passes); then so is the result, and
///      every vertex with a fixed constraint keeps its exact double coordinates.
/// Cost: per step O(V + T) for the Laplacian, O(V·S) exact side tests, plus the guard's
/// search of the moved triangles' pairs (meshing::SoupDefectIndex: a uniform grid of the
/// triangles' boxes kept across the guard's rounds and steps; O(T + pairs·exact predicate)
/// in a step's first round, where most triangles move, O(moved · their neighbours) in the
/// rounds after it; pairs whose extents along the sections' principal normal are disjoint
/// are rejected before the test, so the needles between nearly parallel frames cost no
/// exact test); `iterations`×2 steps.
/// Limitations: uniform (umbrella) weights; remeshing flips and collapses only inside one
/// interface patch and never touches a sliver whose vertices are all fixed (the exact
/// partition's slivers at junction curves and contours stay); the guard undoes steps, so a
/// tight spot can stay jagged.
FairingResult fair_interface_mesh(const meshing::InterfaceMesh& m,
                                  const sections::SectionSet& sections_used,
                                  const FairOptions& opt = {}, const Progress& progress = {});

/// `opt` with the level's defaults filled in where it leaves them open (iterations 0,
/// max_move_fraction < 0, closed_cap_fraction -2): light 10 pairs, bound 1, closed caps as
/// any cap (-1); full 60 pairs, bound 3, closed caps 3. What fair_interface_mesh uses and
/// the reports record.
FairOptions resolved(const FairOptions& opt);

/// `m` without the vertices no triangle uses (those a collapse removed), the others in their
/// order: what the CLI writes. O(V + T).
meshing::InterfaceMesh without_unused_vertices(const meshing::InterfaceMesh& m);

/// Roughness of a mesh: mean over smooth edges (exactly two incident triangles with the
/// same label pair) of the squared angle (rad²) between the two triangles' normals, both
/// oriented toward the larger label. 0 for a union of flat patches meeting only at
/// junction curves. O(T log T).
double roughness(const meshing::InterfaceMesh& m);

}  // namespace xsect::fairing
