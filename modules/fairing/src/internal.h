#pragma once
// Private to xsect::fairing: the CGAL-backed piece behind plain types.
//  - constraints.cpp (Epeck + interval filter): which vertices lie on a section's known
//    region, and on which side of every section plane a point lies.
//  - volume.cpp (Eigen): the per-label volume correction of the smoothing steps.
// The validity guard (degenerate / improperly intersecting triangles among those that moved)
// is meshing::find_soup_defects_of, the validator's predicate.
#include <array>
#include <cstdint>
#include <optional>
#include <utility>
#include <vector>

#include "xsect/meshing/interface_mesh.h"
#include "xsect/meshing/voxel_grid.h"
#include "xsect/sections/section_set.h"

namespace xsect::fairing::detail {

/// Per vertex: may the exact point it was rounded from lie on the closed known region of
/// some section (see classify_vertices in fair.h)? The point is taken as the box
/// p ± (1 ulp + `slack_mm`) per coordinate. O(V·S) filtered exact tests.
std::vector<char> on_known_regions(const std::vector<Point3>& p, const sections::SectionSet& s,
                                   double slack_mm);

/// Exact side (-1, 0, +1) of p with respect to the plane of every section: sign of
/// (p - o)·(u × v), interval-filtered, Epeck when the filter fails. Appends S values.
void section_sides(const Point3& p, const sections::SectionSet& s, std::vector<std::int8_t>& out);

/// Per-label volume keeping (volume.cpp, docs/fairing.md "Volume"): the volumes of the
/// labels != 0 at construction are the targets; `correction` returns the smallest
/// displacement (least squares over the vertices, per coordinate weights `allowed` in
/// {0, 1}: box faces, axis-aligned section planes, fixed vertices) that, added to `step`,
/// gives every label back its target volume to first order. O(T + L^3) per call (L labels).
class VolumeKeeper {
 public:
  VolumeKeeper(const meshing::InterfaceMesh& m, const Point3& centre);
  std::vector<double> volumes(const std::vector<Point3>& p, const meshing::InterfaceMesh& m) const;
  const std::vector<double>& target() const { return target_; }
  std::vector<Point3> correction(const std::vector<Point3>& p, const meshing::InterfaceMesh& m,
                                 const std::vector<Point3>& step,
                                 const std::vector<std::array<double, 3>>& allowed) const;

 private:
  int index(meshing::Label l) const;
  Point3 centre_;
  std::vector<meshing::Label> labels_;
  std::vector<double> target_;
};

/// The target surface (target.cpp, docs/fairing.md "Target surface"): the exact partition
/// rasterised on box_grid(box, spacing) (meshing::rasterize_labels, exact), each label's
/// indicator smoothed with a Gaussian of σ = `sigma_mm` on its own voxel box + 3σ, sampled
/// trilinearly (label 0: 1 − the sum of the others). Cost: one rasterisation + per label
/// O(box voxels · 6σ/spacing); memory 4 bytes per voxel of every label's box.
class SmoothedIndicators {
 public:
  SmoothedIndicators(const meshing::InterfaceMesh& m, const Box3& box, double sigma_mm, double spacing_mm);
  /// out[0] = label 0, out[1 + k] = the k-th label of labels_in(m).
  void values(const Point3& p, std::vector<double>& out) const;
  /// The zero of F_a − F_b nearest to p on the line p + t n (n unit, pointing from a into b),
  /// |t| <= reach, where a and b are the two largest smoothed indicators; none if no such zero.
  std::optional<Point3> zero_along(const Point3& p, const Point3& n, meshing::Label a, meshing::Label b,
                                   double reach) const;
  /// The smoothed indicator of label l at p (0 for a label not in the mesh).
  double value(meshing::Label l, const Point3& p) const;
  double sigma() const { return sigma_; }
  const meshing::VoxelGrid& grid() const { return grid_; }

 private:
  struct Field {
    std::array<int, 3> lo{0, 0, 0}, n{0, 0, 0};  ///< block of the grid: first voxel, size
    std::vector<float> v;                        ///< smoothed indicator on the block
  };
  int index(meshing::Label l) const;
  double sample(const Field& f, const Point3& p) const;
  double sigma_;
  meshing::VoxelGrid grid_;
  std::vector<meshing::Label> labels_;
  std::vector<Field> fields_;
};

}  // namespace xsect::fairing::detail
