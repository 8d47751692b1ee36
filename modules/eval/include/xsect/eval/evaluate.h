#pragma once
/// xsect::eval accuracy against ground truth, behind `xsect evaluate` and `xsect rasterize`
/// (docs/evaluation.md): rasterise a reconstruction's per-label closed surfaces on a voxel
/// grid, then compare two label volumes on that grid (Dice, voxel counts, symmetric surface
/// distance). Plain types only; exact predicates (CGAL Epick) live in
/// xsect/meshing (voxel_grid.h, rasterize.cpp). Reading a truth *volume* (ITK) is not done here: the CLI reads
/// it with ingest::read_label_volume and passes the plain grid and values in.
#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "xsect/common/geometry.h"
#include "xsect/eval/sphere_phantom.h"
#include "xsect/meshing/interface_mesh.h"
#include "xsect/meshing/voxel_grid.h"

namespace xsect::eval {

// The voxel grid and the rasteriser live in xsect::meshing (fairing uses them too).
using meshing::box_grid;
using meshing::check_voxel_grid;
using meshing::rasterize_labels;
using meshing::RasterizeStats;
using meshing::VoxelGrid;

/// Grid of the sphere phantom's truth box (truth_box) at `spacing_mm` (identity direction):
/// n_c = max(1, ceil(extent_c / spacing)) voxels per axis, centred in the box.
/// Throws InputError (field "--spacing") unless spacing_mm is finite and > 0, or if the grid
/// would exceed 2^31 - 1 voxels.
VoxelGrid sphere_truth_grid(const SpherePhantom& ph, double spacing_mm);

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
