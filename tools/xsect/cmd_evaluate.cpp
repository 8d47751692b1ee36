// xsect evaluate OUTDIR --truth TRUTH [--spacing MM] [--json FILE]: accuracy of a
// reconstruction against ground truth (docs/evaluation.md).
// xsect rasterize OUTDIR --reference REF -o labels.nrrd: the reconstruction as a label volume
// on the grid of REF (for 3D Slicer).
// Thin bindings of xsect::eval (evaluate.h); truth/reference volumes are read through the
// ingest module's plain-type reader (ITK stays in modules/ingest).
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>

#include "xsect/command.h"
#include "xsect/labelmap.h"
#include "xsect/meshes.h"
#include "xsect/common/errors.h"
#include "xsect/eval/evaluate.h"
#include "xsect/eval/sphere_phantom.h"
#include "xsect/ingest/ingest.h"
#include "xsect/ingest/label_image_io.h"
#include "xsect/io/mesh_io.h"
#include "xsect/sections/io.h"

namespace fs = std::filesystem;

namespace {

bool ends_with(const std::string& s, const std::string& suffix) {
  return s.size() >= suffix.size() && s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

/// A 3D label volume read by ingest as a grid plus values; InputError naming `path` if 2D.
xsect::eval::VoxelGrid grid_of_volume(const xsect::ingest::LabelVolume& v, const std::string& path,
                                      const std::string& field) {
  if (v.file_dimension != 3 || !v.has_header_geometry)
    throw xsect::InputError(path, std::nullopt, field,
                            "must be a 3D label volume with geometry (NIfTI, NRRD, MetaImage, INRIMAGE), "
                            "has " + std::to_string(v.file_dimension) + " dimensions");
  xsect::eval::VoxelGrid g;
  g.size = v.size;
  g.origin = v.origin;
  g.spacing = v.spacing;
  g.direction = v.direction;
  xsect::eval::check_voxel_grid(g, path);
  return g;
}

xsect::meshing::InterfaceMesh read_outdir_mesh(const std::string& outdir) {
  const fs::path p = fs::path(outdir) / "interfaces.vtp";
  if (!fs::is_regular_file(p))
    throw xsect::InputError(p.string(), std::nullopt, "", "missing",
                            "OUTDIR must be a folder written by `xsect reconstruct`");
  return xsect::io::read_interface_vtp(p.string());
}


struct EvaluateArgs {
  std::vector<std::string> truths;
  std::string outdir, json;
  double spacing = 1.0;
  bool within_box = false;
  CLI::Option* spacing_opt = nullptr;
};

int run_evaluate(const EvaluateArgs& a) {
  using namespace xsect::eval;
  VoxelGrid grid;
  std::vector<std::int32_t> truth;
  if (!a.json.empty()) xsect::cli::check_output_file_folder(a.json);  // before the work
  const std::string& first = a.truths.front();
  const bool meshes = xsect::io::is_surface_path(first);
  if (a.truths.size() > 1 && !meshes)
    throw CLI::ValidationError("--truth", "several truths only for closed meshes (.stl, .ply, .obj, .vtp, .off)");
  if (a.within_box && !meshes)
    throw CLI::ValidationError("--within-box", "applies to mesh truths only");
  if (meshes) {
    // Closed surfaces, label = order (1, 2, ...), the last one containing a voxel wins:
    // the same rule as `xsect slice` on meshes, so a simulated protocol is scored against
    // exactly the object it was simulated on. Grid: the meshes' bounding box at --spacing.
    for (const auto& t : a.truths)
      if (!xsect::io::is_surface_path(t)) throw CLI::ValidationError("--truth", "mix of meshes and other truths: " + t);
    const auto labelled = xsect::cli::read_labelled_meshes(a.truths);
    std::vector<xsect::meshing::LabelSurface> surfaces;
    for (const auto& m : labelled) {
      xsect::ingest::check_closed_mesh(m);
      surfaces.push_back({m.label, m.vertices, {}});
      for (const auto& t : m.triangles) surfaces.back().triangles.push_back({t[0], t[1], t[2]});
    }
    xsect::Box3 box = xsect::ingest::meshes_bounds(labelled);
    if (a.within_box) {
      // A sweep covers part of the object: score inside the reconstruction's box only.
      const std::string sp = (fs::path(a.outdir) / "sections.json").string();
      if (!fs::is_regular_file(sp))
        throw xsect::InputError(sp, std::nullopt, "", "missing", "--within-box needs OUTDIR/sections.json");
      const auto used = xsect::sections::read_sections_json(sp);
      if (!used.box) throw xsect::InputError(sp, std::nullopt, "box", "missing");
      box.min = {std::max(box.min.x, used.box->min.x), std::max(box.min.y, used.box->min.y),
                 std::max(box.min.z, used.box->min.z)};
      box.max = {std::min(box.max.x, used.box->max.x), std::min(box.max.y, used.box->max.y),
                 std::min(box.max.z, used.box->max.z)};
      if (!(box.min.x < box.max.x && box.min.y < box.max.y && box.min.z < box.max.z))
        throw xsect::InputError(sp, std::nullopt, "box", "does not meet the truth meshes");
    }
    grid = box_grid(box, a.spacing);
    truth = rasterize_closed_surfaces(surfaces, a.truths, grid);
  } else if (ends_with(first, ".json")) {
    const SpherePhantom ph = read_truth_json(first);
    grid = sphere_truth_grid(ph, a.spacing);
    truth = rasterize_sphere_phantom(ph, grid);
  } else {
    if (a.spacing_opt->count())
      throw CLI::ValidationError("--spacing", "applies to a phantom truth.json or meshes only; a truth "
                                              "volume is evaluated on its own grid");
    xsect::ingest::LabelVolume v = xsect::ingest::read_label_volume(first);
    grid = grid_of_volume(v, first, "truth");
    truth = std::move(v.values);
  }
  const xsect::meshing::InterfaceMesh m = read_outdir_mesh(a.outdir);
  Evaluation e = evaluate_reconstruction(m, grid, truth);
  for (const auto& t : a.truths) e.truth_source += (e.truth_source.empty() ? "" : " ") + t;
  e.reconstruction_source = (fs::path(a.outdir) / "interfaces.vtp").string();
  const std::string json_path =
      a.json.empty() ? (fs::path(a.outdir) / "evaluation.json").string() : a.json;
  std::ofstream f(json_path, std::ios::binary);
  if (!f) throw xsect::InputError(json_path, std::nullopt, "--json", "cannot open for writing");
  f << evaluation_to_json(e);
  f.close();
  if (!f) throw xsect::InputError(json_path, std::nullopt, "--json", "write failed");
  std::cout << evaluation_table(e) << "report: " << json_path << "\n";
  return 0;
}

}  // namespace

namespace xsect::cli {

void write_labelmap_on_reference(const meshing::InterfaceMesh& m, const std::string& reference,
                                 const std::string& output) {
  xsect::ingest::LabelVolume v = xsect::ingest::read_label_volume(reference);
  const xsect::eval::VoxelGrid grid = grid_of_volume(v, reference, "reference");
  xsect::eval::RasterizeStats st;
  v.values = xsect::eval::rasterize_labels(m, grid, &st);
  xsect::ingest::write_label_volume(v, output);
  std::size_t labelled = 0;
  for (std::int32_t l : v.values) labelled += l != 0;
  if (!globals().quiet)
    std::cout << "rasterized " << st.surfaces << " label surfaces on " << grid.size[0] << " x "
              << grid.size[1] << " x " << grid.size[2] << " voxels (" << labelled
              << " labelled) in " << st.seconds << " s\n  labels: " << output << "\n";
  if (st.overlap_voxels || st.bad_winding_voxels)
    note("reconstruction not a valid partition: " + std::to_string(st.overlap_voxels) +
         " voxels in several surfaces, " + std::to_string(st.bad_winding_voxels) +
         " with winding other than 0/1");
}

}  // namespace xsect::cli

namespace {

struct RasterizeArgs {
  std::string outdir, reference, output;
};

int run_rasterize(const RasterizeArgs& a) {
  if (!xsect::ingest::is_label_volume_path(a.output) || ends_with(a.output, ".inr") || ends_with(a.output, ".inr.gz"))
    throw CLI::ValidationError("-o", "'" + a.output + "': expected a label volume file (.nrrd, .nhdr, .nii, .nii.gz, .mha, .mhd)");
  xsect::cli::check_output_file_folder(a.output);
  xsect::cli::write_labelmap_on_reference(read_outdir_mesh(a.outdir), a.reference, a.output);
  return 0;
}

xsect::cli::Register reg_evaluate{45, [](CLI::App& app) -> std::function<int()> {
  auto a = std::make_shared<EvaluateArgs>();
  auto* c = app.add_subcommand("evaluate", "accuracy of a reconstruction against ground truth "
                                           "(Dice, surface distance per label)");
  c->footer(
      "Rasterises OUTDIR/interfaces.vtp (one closed surface per label) on the truth grid and\n"
      "compares voxel labels. TRUTH is a phantom truth.json (grid: its box at --spacing) or\n"
      "a 3D label volume (.nrrd, .nhdr, .nii, .nii.gz, .mha, .mhd, .inr, .inr.gz; its own grid) or closed\n"
      "meshes (.stl, .ply, .obj, .vtp, .off; label = order, the last containing a voxel wins; grid:\n"
      "their bounding box at --spacing). Prints a\n"
      "table and writes the report to --json FILE or OUTDIR/evaluation.json.\n"
      "Details: docs/evaluation.md.");
  c->add_option("outdir", a->outdir, "folder written by `xsect reconstruct`")
      ->required()
      ->check(CLI::ExistingDirectory);
  c->add_option("--truth", a->truths,
                "truth.json of `xsect phantom`, a 3D label volume, or closed meshes (label = "
                "order, last containing wins; repeat --truth or list several)")
      ->required();
  a->spacing_opt = c->add_option("--spacing", a->spacing,
                                 "voxel size in mm for a truth.json or mesh grid (default 1)")
                       ->check(CLI::PositiveNumber);
  c->add_flag("--within-box", a->within_box,
              "mesh truth: score only inside the reconstruction's box (OUTDIR/sections.json), "
              "for sweeps that cover part of the object");
  c->add_option("--json", a->json, "report path (default OUTDIR/evaluation.json)")->check(xsect::cli::nonempty_path());
  return [a] { return run_evaluate(*a); };
}};

xsect::cli::Register reg_rasterize{46, [](CLI::App& app) -> std::function<int()> {
  auto a = std::make_shared<RasterizeArgs>();
  auto* c = app.add_subcommand("rasterize", "reconstruction -> label volume on the grid of a "
                                            "reference volume");
  c->footer(
      "Labels every voxel centre of REF's grid (origin, spacing, direction) by the label\n"
      "surface of OUTDIR/interfaces.vtp containing it (0 outside all) and writes the volume\n"
      "(.nrrd, .nhdr, .nii, .nii.gz, .mha, .mhd), e.g. for 3D Slicer. REF's voxel values are\n"
      "not used. Details: docs/evaluation.md.");
  c->add_option("outdir", a->outdir, "folder written by `xsect reconstruct`")
      ->required()
      ->check(CLI::ExistingDirectory);
  c->add_option("--reference", a->reference, "3D volume whose grid to use")->required();
  c->add_option("-o,--output", a->output, "label volume to write")->required()->check(xsect::cli::nonempty_path());
  return [a] { return run_rasterize(*a); };
}};

}  // namespace
