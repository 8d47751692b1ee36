#pragma once
/// xsect::eval sphere phantoms: labelled objects with an analytic ground truth, sliced by
/// known planes (the four-sphere case of Fig. 12 of Barequet & Vaxman 2009), behind
/// `xsect phantom spheres`. Format of truth.json and measured sizes: docs/phantoms.md.
///
/// Label of a point = bitmask of the spheres that contain it (sphere i -> bit i), so four
/// spheres give labels 1..15 ("A", "B", "AB", ..., "ABCD"); 0 = outside every sphere.
///
/// Sections are exact overlays: every plane cuts each sphere in a circle, each circle is
/// replaced by a polygon of M vertices on it (inscribed, computed in double), the polygons
/// (and, for fan frames, the fan-shaped known region) are overlaid exactly (CGAL
/// Arrangement_2 with Epeck, in src/sphere_phantom_overlay.cpp), each face is labelled by the
/// polygons containing it, and every overlay vertex is rounded to double once, so neighbouring
/// regions share identical vertices and edges. The rounded overlay is checked to have the
/// same combinatorics as the exact one (no rounding-induced crossing or flip).
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "xsect/common/geometry.h"
#include "xsect/sections/section_set.h"

namespace xsect::eval {

struct Sphere {
  Point3 center;      ///< world mm
  double radius = 0;  ///< mm, > 0
};

/// Ground truth: up to kMaxPhantomSpheres spheres; sphere i carries label bit i.
struct SpherePhantom {
  std::vector<Sphere> spheres;
};

inline constexpr std::size_t kMaxPhantomSpheres = 8;

/// The default phantom: four spheres of radius 27 mm centred on the vertices of a regular
/// tetrahedron of edge 30 mm (centroid at (10, -20, 40) mm, turned 20° about z so no edge is
/// axis-aligned). All 15 labels have volume: about 42 cm³ per single label, 7.6 cm³ per
/// pair, 4.0 cm³ per triple, 4.8 cm³ for ABCD (Monte Carlo, docs/phantoms.md).
SpherePhantom default_sphere_phantom();

/// Ground-truth label of p: bit i set iff |p - c_i| < r_i (open balls; a point on a sphere
/// counts as outside it, a measure-zero choice). Cost O(#spheres).
sections::Label label_at(const SpherePhantom& ph, const Point3& p);

/// Bounding box of the spheres grown on every side by 10% of its extent along that axis:
/// the box written to truth.json for rasterising the truth.
Box3 truth_box(const SpherePhantom& ph);

/// "A", "B", "AB", ..., the letters of the set bits in increasing bit order. \pre 0 < id.
std::string sphere_label_name(sections::Label id);
/// Label table for `n_spheres` spheres: ids 1 .. 2^n - 1, names as above, distinct colours.
std::vector<sections::LabelInfo> sphere_label_table(std::size_t n_spheres);

/// Throws InputError (naming `source_name`, the field and the problem) unless the phantom
/// has 1..kMaxPhantomSpheres spheres with finite centres and finite positive radii.
void check_sphere_phantom(const SpherePhantom& ph, const std::string& source_name);

enum class PlaneFamily { parallel, orthogonal, oblique, fan };

/// "parallel", "orthogonal", "oblique", "fan".
std::string to_string(PlaneFamily f);
/// Inverse of to_string; nullopt for an unknown name.
std::optional<PlaneFamily> parse_plane_family(std::string_view name);
/// Section count when --count is not given: parallel 15, orthogonal 3, oblique 20, fan 14.
int default_plane_count(PlaneFamily f);
/// Polygon vertices per circle when --segments is not given, chosen so the default inputs
/// land near the paper's sizes (docs/phantoms.md): parallel 32 (15 sections, 2,404
/// vertices), orthogonal 64, oblique 12 (20 sections, 1,515 vertices), fan 12 (14 frames,
/// 878 vertices; never below 12, the paper's ~550 would need octagons).
int default_segments(PlaneFamily f);

/// Options of `xsect phantom spheres`. Unset optionals take the family defaults above.
struct SpherePhantomOptions {
  PlaneFamily planes = PlaneFamily::parallel;  ///< --planes
  /// --count N (>= 1). parallel: N equally spaced axial planes strictly inside the z extent;
  /// oblique: N random planes; fan: N frames along the sweep; orthogonal: must be 3.
  std::optional<int> count;
  /// --seed S: oblique normals/offsets and the fan's pose jitter (parallel, orthogonal: unused).
  std::uint64_t seed = 1;
  /// --segments M (>= 8): polygon vertices per full circle; a fan arc of angle a gets
  /// ceil(M·a/360°) edges.
  std::optional<int> segments;
  /// Fan frames (ultrasound-like): opening angle, and the depth range as fractions of the
  /// phantom's extent radius R (max over spheres of |c_i - centroid| + r_i).
  double fan_opening_deg = 65;
  double fan_min_depth = 0.40;  ///< × R from the apex
  double fan_max_depth = 1.40;  ///< × R from the apex (the apex sits 1.15 R above the centroid)
};

/// What make_sphere_phantom_sections resolved and measured (printed by the CLI).
struct SpherePhantomStats {
  int count = 0;            ///< sections written
  int segments = 0;         ///< polygon vertices per full circle used
  int skipped_planes = 0;   ///< parallel/orthogonal planes that missed every sphere
  int redraws = 0;          ///< oblique planes drawn again (missed every sphere, or rounding)
  int rounding_redraws = 0;  ///< of those, redrawn because rounding changed the overlay
  std::size_t vertices = 0;  ///< region vertices (sections::count_vertices)
  std::size_t regions = 0;
};

/// Slices the phantom by the chosen plane family (see SpherePhantomOptions) into a
/// SectionSet: ids "s00", "s01", ...; orthonormal (u, v), origin on the plane; full known
/// planes except the fan family (known region = the fan polygon, an annular sector with
/// polygonised arcs, traced through the overlay so it shares the rounded vertices); label
/// table sphere_label_table(#spheres); no box (the reconstruction derives it). Label-0 area
/// is not written. Deterministic: same phantom + options -> same bits.
/// \throws InputError for bad options (count < 1, segments < 8, count != 3 for orthogonal,
///         fan angles/depths out of range) or a bad phantom (check_sphere_phantom).
/// Cost: per section one exact arrangement of <= #spheres·M + fan segments (~10 ms).
/// Limitations: a plane grazing a sphere within 1e-6·r is taken as missing it; a parallel or
/// orthogonal plane whose rounded overlay would change combinatorics (never seen; needs two
/// overlay vertices within ~1e-15 relative) throws InternalError, an oblique one is redrawn.
sections::SectionSet make_sphere_phantom_sections(const SpherePhantom& ph,
                                                  const SpherePhantomOptions& opt = {},
                                                  SpherePhantomStats* stats = nullptr);

/// truth.json (docs/phantoms.md): {"format":"xsect-truth","version":1,"kind":"spheres",
/// "spheres":[{"center":[x,y,z],"radius":r},...],"labels":"bitmask","box":{"min":[..],"max":[..]}}.
std::string truth_to_json(const SpherePhantom& ph);
/// Writes truth_to_json(ph) to `path`; InputError if the file cannot be written.
void write_truth_json(const SpherePhantom& ph, const std::string& path);
/// Parses and checks truth JSON; InputError naming `source_name`, the field and the problem.
SpherePhantom parse_truth_json(const std::string& text, const std::string& source_name);
SpherePhantom read_truth_json(const std::string& path);

}  // namespace xsect::eval
