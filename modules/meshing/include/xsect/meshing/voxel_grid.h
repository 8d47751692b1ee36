#pragma once
/// xsect::meshing voxel grids and the exact rasterisation of an interface mesh's label
/// surfaces (used by xsect::eval for accuracy and by xsect::fairing for its target surface).
/// Plain types only; exact predicates (CGAL Epick) live in src/rasterize.cpp.
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "xsect/common/geometry.h"
#include "xsect/meshing/interface_mesh.h"

namespace xsect::meshing {

/// A regular grid of voxel centres (ITK convention, LPS mm): centre of voxel (i, j, k) is
///   origin + direction · (spacing[0]·i, spacing[1]·j, spacing[2]·k),
/// direction[r][c] = row r, column c. Voxel (i, j, k) has index i + size[0]·(j + size[1]·k).
struct VoxelGrid {
  std::array<int, 3> size{0, 0, 0};
  Point3 origin;
  std::array<double, 3> spacing{1, 1, 1};
  std::array<std::array<double, 3>, 3> direction{{{1, 0, 0}, {0, 1, 0}, {0, 0, 1}}};

  std::size_t voxel_count() const {
    return std::size_t(size[0]) * std::size_t(size[1]) * std::size_t(size[2]);
  }
  Point3 centre(int i, int j, int k) const;  ///< world position of a voxel centre
};

/// Throws InputError (file `source_name`, field "size" / "spacing" / "direction") unless every
/// size is >= 1 with at most 2^31 - 1 voxels in all, every spacing is finite and > 0, and the
/// direction columns are unit and pairwise orthogonal within 1e-4 (float headers; distances
/// in mm assume an orthonormal frame).
void check_voxel_grid(const VoxelGrid& g, const std::string& source_name);

/// The same grid for any box: n_c = max(1, ceil(extent_c / spacing)) voxels per axis,
/// centred in `box`, identity direction. sphere_truth_grid is box_grid(truth_box(ph), ·).
VoxelGrid box_grid(const Box3& box, double spacing_mm);

/// What rasterize_labels did; a valid reconstruction has overlap_voxels == 0 and
/// bad_winding_voxels == 0.
struct RasterizeStats {
  std::size_t surfaces = 0;            ///< label surfaces cast (labels != 0 in the mesh)
  std::size_t crossings = 0;           ///< (row, triangle) hits
  std::size_t overlap_voxels = 0;      ///< voxels inside two or more label surfaces
  std::size_t bad_winding_voxels = 0;  ///< voxels with a winding number other than 0 or 1
  double seconds = 0;
};

/// Labels the voxel centres of `g` by the reconstruction: a centre gets label l if it lies
/// inside the closed surface extract_label_surface(m, l) (winding number != 0),
/// 0 if it lies inside none. Centres inside several surfaces (an invalid mesh) take the
/// smallest such label and are counted in stats->overlap_voxels.
///
/// Method: the mesh is mapped once into continuous index space (inverse of
/// direction·diag(spacing), one rounding per coordinate); there every grid row is the exact
/// line {y = j, z = k} and every centre an integer point. Per label surface and triangle,
/// each row in the triangle's (y, z) bounding box is tested for a hit with exact 2D
/// orientations, under the symbolic perturbation (x - δ, y + ε, z + ε²), δ ≫ ε ≫ ε² > 0:
/// a row through an edge or a vertex hits exactly one of the triangles around it, a
/// triangle seen edge-on is never hit, and a centre exactly on a triangle counts as before
/// it along +x. The first centre past the crossing is found by an exact orient3d search
/// seeded by the double crossing abscissa. No epsilon anywhere.
/// Result: exact for the mesh as mapped into index space.
/// Cost: O(T · R_t) exact predicates (R_t = rows in a triangle's bounding box, summed over
/// label surfaces, so ~2 T·R_t) + O(E log E) to sort the E crossings + O(voxels).
/// Memory: voxels · 4 bytes + E · 16 bytes.
/// \throws InputError (check_voxel_grid, source "grid") for a bad grid.
std::vector<std::int32_t> rasterize_labels(const InterfaceMesh& m, const VoxelGrid& g,
                                           RasterizeStats* stats = nullptr);

}  // namespace xsect::meshing
