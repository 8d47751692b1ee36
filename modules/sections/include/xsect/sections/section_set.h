#pragma once
/// xsect::sections — the sections model (DESIGN.md §1). Owns the plain data every stage
/// exchanges: planes with orthonormal in-plane axes, known regions, labelled regions and
/// the label table. No CGAL/ITK/VTK here; exact checks live in src/.
#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "xsect/common/geometry.h"

namespace xsect::sections {

using Label = std::int32_t;  ///< 0 = background ("air"); 1..L tissues

struct LabelInfo {
  Label id = 0;
  std::string name;
  std::array<double, 3> color{0.5, 0.5, 0.5};  ///< RGB in [0, 1]
};

/// A labelled polygon of a section image, in the section's (u, v) mm coordinates.
struct Region {
  Label label = 0;
  Polygon2WithHoles shape;
};

/// One planar cross-section. World point of (s, t) = origin + s*u + t*v.
struct Section {
  std::string id;
  Point3 origin;
  Vector3 u{1, 0, 0}, v{0, 1, 0};  ///< orthonormal in-plane axes; normal n = u x v
  /// Where data exist; std::nullopt = the whole plane is known.
  std::optional<std::vector<Polygon2WithHoles>> known;
  /// Partition of (part of) the known region into labelled polygons; known area that no
  /// region covers is label 0. Regions do not overlap; adjacent regions share edges.
  std::vector<Region> regions;

  Vector3 normal() const { return cross(u, v); }
  /// u x v divided by its length, in double: THE normal of the section's plane. The core
  /// takes these doubles as exact (DESIGN §3); the plane is { y : unit_normal()·(y - origin)
  /// = 0 } exactly, and validate_sections decides "same plane" on it (docs/sections.md).
  Vector3 unit_normal() const {
    const Vector3 n = normal();
    const double l = norm(n);
    return {n.x / l, n.y / l, n.z / l};
  }
  Point3 to_world(const Point2& p) const { return origin + p.x * u + p.y * v; }
  Point2 to_plane(const Point3& p) const {
    const Point3 d = p - origin;
    return {dot(d, u), dot(d, v)};
  }
};

struct SectionSet {
  std::string units = "mm";
  std::vector<LabelInfo> labels;  ///< label table; ids used by regions must be listed (0 implicit)
  std::optional<Box3> box;        ///< reconstruction box; nullopt = derived (DESIGN.md §2)
  std::vector<Section> sections;

  const LabelInfo* find_label(Label id) const {
    for (const auto& l : labels)
      if (l.id == id) return &l;
    return nullptr;
  }
};

/// Counts for reports (Table 1 of the paper: "input vertices").
std::size_t count_vertices(const Section& s);
std::size_t count_vertices(const SectionSet& s);

}  // namespace xsect::sections
