#pragma once
/// xsect::eval accuracy against ground truth, behind `xsect evaluate` and `xsect rasterize`
/// (docs/evaluation.md): rasterise a reconstruction's per-label closed surfaces on a voxel
/// grid, then compare two label volumes on that grid (Dice, voxel counts, symmetric surface
/// distance). Plain types only; exact predicates (CGAL Epick) live in
/// src/evaluate_rasterize.cpp. Reading a truth *volume* (ITK) is not done here: the CLI reads
/// it with ingest::read_label_volume and passes the plain grid and values in.
#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "xsect/common/geometry.h"
#include "xsect/eval/sphere_phantom.h"
#include "xsect/meshing/interface_mesh.h"

namespace xsect::eval {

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

/// Grid of the sphere phantom's truth box (truth_box) at `spacing_mm` (identity direction):
/// n_c = max(1, ceil(extent_c / spacing)) voxels per axis, centred in the box.
/// Throws InputError (field "--spacing") unless spacing_mm is finite and > 0, or if the grid
/// would exceed 2^31 - 1 voxels.
VoxelGrid sphere_truth_grid(const SpherePhantom& ph, double spacing_mm);

/// The same grid for any box: n_c = max(1, ceil(extent_c / spacing)) voxels per axis,
/// centred in `box`, identity direction. sphere_truth_grid is box_grid(truth_box(ph), ·).
VoxelGrid box_grid(const Box3& box, double spacing_mm);

/// Truth from closed surfaces (e.g. the models a protocol was simulated on): every voxel
/// centre gets the label of the *last* surface in `surfaces` containing it (winding number
/// != 0), 0 if none -- the rule of `xsect slice` for nested meshes (outer first).
/// Throws InputError naming `names[i]` (field "truth") if surface i is not closed (some
/// voxel centre with a winding other than 0 or 1). Cost: one rasterize_labels per surface.
std::vector<std::int32_t> rasterize_closed_surfaces(const std::vector<meshing::LabelSurface>& surfaces,
                                                    const std::vector<std::string>& names,
                                                    const VoxelGrid& g);

/// label_at(ph, centre) for every voxel, in grid index order. Cost O(voxels · #spheres).
std::vector<std::int32_t> rasterize_sphere_phantom(const SpherePhantom& ph, const VoxelGrid& g);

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
/// inside the closed surface meshing::extract_label_surface(m, l) (winding number != 0),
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
std::vector<std::int32_t> rasterize_labels(const meshing::InterfaceMesh& m, const VoxelGrid& g,
                                           RasterizeStats* stats = nullptr);

/// Scores of one label (truth vs reconstruction on the same grid).
struct LabelScore {
  std::int32_t label = 0;
  std::size_t truth_voxels = 0, reconstruction_voxels = 0, intersection_voxels = 0;
  /// 2|T ∩ R| / (|T| + |R|); 0 when the label is in only one of the two.
  double dice = 0;
  /// Symmetric surface distance in mm between the label's boundary voxels (a voxel of the
  /// label with a 6-neighbour of another label or outside the grid) in truth and
  /// reconstruction: distances from every boundary voxel centre of one to the nearest of
  /// the other, both ways, pooled. Unset when the label is missing from either volume.
  std::optional<double> mean_surface_distance_mm;
  std::optional<double> hd95_mm;  ///< 95th percentile (nearest rank) of the pooled distances
  std::optional<double> hausdorff_mm;  ///< maximum of the pooled distances
};

struct Evaluation {
  VoxelGrid grid;
  std::vector<LabelScore> labels;  ///< every label != 0 in truth or reconstruction, sorted
  /// Mean Dice over labels present in the truth (labels only in the reconstruction are
  /// listed with Dice 0 but not averaged); 0 when the truth has no label.
  double mean_dice = 0;
  std::size_t truth_labels = 0;  ///< labels != 0 present in the truth
  std::size_t voxels_differing = 0;  ///< voxels whose labels differ
  RasterizeStats raster;             ///< filled by evaluate_reconstruction
  std::string truth_source, reconstruction_source;  ///< for the report (may be empty)
};

/// Compares two label volumes on `g` (same index order). Distances use the grid's spacing
/// (the frame is orthonormal, check_voxel_grid), with an exact squared Euclidean distance
/// transform (separable, Felzenszwalb–Huttenlocher) over the bounding box of the label's
/// boundary voxels in both volumes.
/// \pre truth.size() == recon.size() == g.voxel_count() (InternalError otherwise)
/// Cost: O(voxels) for counts + per label O(box voxels) for the two distance transforms.
Evaluation compare_label_volumes(const VoxelGrid& g, const std::vector<std::int32_t>& truth,
                                 const std::vector<std::int32_t>& recon);

/// rasterize_labels(m, g) then compare_label_volumes(g, truth, ·), with the raster stats.
Evaluation evaluate_reconstruction(const meshing::InterfaceMesh& m, const VoxelGrid& g,
                                   const std::vector<std::int32_t>& truth);

/// evaluation.json (docs/evaluation.md): {"format":"xsect-evaluation","version":1,
/// "truth":..,"reconstruction":..,"grid":{size,origin,spacing,direction},"mean_dice":..,
/// "truth_labels":..,"voxels_differing":..,"rasterize":{..},"labels":[{"label","dice",
/// "truth_voxels","reconstruction_voxels","intersection_voxels",
/// "mean_surface_distance_mm","hd95_mm","hausdorff_mm"},..]}; missing distances are null.
std::string evaluation_to_json(const Evaluation& e);

/// A fixed-width table, one row per label, then the mean Dice line (the CLI's stdout).
std::string evaluation_table(const Evaluation& e);

}  // namespace xsect::eval
