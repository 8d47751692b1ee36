// `xsect fair OUTDIR [-o OUTDIR2] [--fair light|full] [--sections FILE]`: fairs a
// reconstruction folder (DESIGN.md §3 step 7, docs/fairing.md) and writes the faired
// meshes plus fairing.json.
#include <algorithm>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <thread>
#include <nlohmann/json.hpp>

#include "xsect/command.h"
#include "xsect/fairing_report.h"
#include "xsect/common/errors.h"
#include "xsect/fairing/fair.h"
#include "xsect/io/mesh_io.h"
#include "xsect/meshing/label_stats.h"
#include "xsect/sections/io.h"

namespace xsect::cli {

void add_fair_options(CLI::App* c, std::string& level, fairing::FairOptions& opt) {
  c->add_option("--fair", level,
                "fairing: none (the exact piecewise-planar partition), light (guarded Taubin "
                "smoothing within the displacement bound, 10 pairs: the default, accurate on real "
                "label maps), full (rounder: 3x the bound, caps closed off by data rounded, 60 pairs: "
                "closer to the truth on smooth objects cut by full planes, farther on partial fans "
                "and multi-organ label maps); docs/fairing.md")
      ->check(CLI::IsMember({"none", "light", "full"}))
      ->capture_default_str();
  c->add_option("--fair-iterations", opt.iterations,
                "Taubin lambda/mu pairs (0: the level's default, light 10, full 60)")
      ->check(CLI::Range(0, 10000))
      ->capture_default_str();
  c->add_option("--fair-max-move", opt.max_move_fraction,
                "between sections a free vertex moves at most this fraction of its distance to the "
                "straight line between its interface's nearest contours (0: no bound; default: the "
                "level's, light 1, full 3; docs/fairing.md)")
      ->check(CLI::Range(0.0, 1e6));
  c->add_option("--fair-split", opt.split_long_edges,
                "before smoothing, split edges longer than 4/3 of the median edge length, so the few long "
                "triangles of a very coarse mesh can bend (true|false; "
                "full did this until 2026-12-14)")
      ->capture_default_str();
  c->add_option("--fair-curvature", opt.curvature_allowance,
                "extra move allowed between sections, as a fraction of the distance between the two contours")
      ->check(CLI::Range(0.0, 1e6))
      ->capture_default_str();
  c->add_option("--fair-cap", opt.cap_move_fraction,
                "beyond the last contour (caps) a free vertex moves at most this fraction of its "
                "distance to the nearest known region of a section (0: open caps stay)")
      ->check(CLI::Range(0.0, 1e6))
      ->capture_default_str();
  c->add_option("--fair-closed-cap", opt.closed_cap_fraction,
                "caps closed off by a section's known region beyond them move at most this fraction "
                "of their distance to the nearest known region (-1: as --fair-cap; default: the "
                "level's, light -1, full 3)")
      ->check(CLI::Range(-1.0, 1e6));
  c->add_option("--fair-toward", opt.toward_interpolant,
                "between sections a vertex moves only toward the straight interpolation of its "
                "nearest contours (true|false)")
      ->capture_default_str();
  c->add_option("--fair-volume", opt.keep_volume,
                "keep every label's volume at the exact partition's (smoothing alone shrinks "
                "convex and thin parts): true|false")
      ->capture_default_str();
  c->add_option("--fair-target", opt.target_sigma,
                "target surface: after smoothing, move free interface vertices onto the zero of the "
                "exact partition's label indicators smoothed by a Gaussian of this sigma in mm (0: off)")
      ->check(CLI::Range(0.0, 1e3))
      ->capture_default_str();
  c->add_option("--fair-target-spacing", opt.target_spacing,
                "grid spacing in mm of the target surface's smoothed indicators (0: sigma/2)")
      ->check(CLI::Range(0.0, 1e3))
      ->capture_default_str();
  c->add_option("--fair-target-thin", opt.target_thin,
                "with --fair-target: hold vertices where a side's smoothed indicator one sigma "
                "inside is below this (thin parts; 0: off)")
      ->check(CLI::Range(0.0, 1.0))
      ->capture_default_str();
  c->add_option("--fair-target-steps", opt.target_steps, "steps toward the target surface")
      ->check(CLI::Range(0, 1000))
      ->capture_default_str();
  c->add_option_function<std::string>(
       "--fair-remesh", [&opt](const std::string& v) { opt.remesh = v == "on"; },
       "remeshing: angle-improving edge flips inside interface patches and tangential relaxation "
       "of free vertices, guarded (on|off; default on)")
      ->check(CLI::IsMember({"on", "off"}));
  c->add_option("--fair-flip-angle", opt.flip_max_normal_deg,
                "remeshing: flip an edge only where its two triangles bend less than this (degrees)")
      ->check(CLI::Range(0.0, 180.0))
      ->capture_default_str();
  c->add_option("--fair-collapse-below", opt.collapse_below_deg,
                "remeshing: collapse the shortest edge of triangles whose smallest angle is below this "
                "(degrees; 0: no collapses)")
      ->check(CLI::Range(0.0, 60.0))
      ->capture_default_str();
  c->add_option("--fair-collapse-short", opt.collapse_short_fraction,
                "remeshing: an edge shorter than this fraction of the median edge length gets "
                "--fair-collapse-slack beyond the displacement bound")
      ->check(CLI::Range(0.0, 1e3))
      ->capture_default_str();
  c->add_option("--fair-collapse-slack", opt.collapse_slack_fraction,
                "remeshing: a short edge's collapse may move the surface this fraction of the edge's "
                "length beyond the displacement bound")
      ->check(CLI::Range(0.0, 1e3))
      ->capture_default_str();
  c->add_option("--fair-collapse-angle", opt.collapse_max_normal_deg,
                "remeshing: a collapse turns no triangle by more than this (degrees)")
      ->check(CLI::Range(0.0, 180.0))
      ->capture_default_str();
  c->add_option("--fair-remesh-before", opt.remesh_before,
                "remeshing: also collapse and flip before the smoothing (true|false)")
      ->capture_default_str();
  c->add_option("--fair-contour-step", opt.fixed_virtual_step,
                "the Taubin pair's second step sees each contour vertex where its own first step "
                "would put it (true|false; false: unmoved, the behaviour before 2026-12-14)")
      ->capture_default_str();
  c->add_option("--fair-relax-steps", opt.relax_steps, "remeshing: tangential relaxation steps")
      ->check(CLI::Range(0, 1000))
      ->capture_default_str();
}

namespace {
nlohmann::json angles_json(const fairing::MinAngleStats& a) {
  return {{"min_deg", a.min_deg}, {"p5_deg", a.p5_deg}, {"median_deg", a.median_deg},
          {"below_10deg", a.below_10}, {"below_30deg", a.below_30}};
}
}  // namespace

nlohmann::json fairing_json(const meshing::InterfaceMesh& m, const fairing::FairingResult& r,
                            const fairing::FairOptions& opt_in) {
  const fairing::FairOptions opt = fairing::resolved(opt_in);  // the level's defaults filled in
  const fairing::FairingStats& st = r.stats;
  nlohmann::json rep;
  rep["options"] = {{"fair", fairing::to_string(st.level)},
                    {"iterations", st.iterations},
                    {"lambda", st.lambda},
                    {"mu", st.mu},
                    {"fixed_virtual_step", st.level != fairing::FairLevel::none && opt.fixed_virtual_step},
                    {"split_long_edges", opt.split_long_edges},
                    {"split_factor", opt.split_factor},
                    {"split_passes", opt.split_passes},
                    {"max_halvings", opt.max_halvings},
                    {"max_move_fraction", st.max_move_fraction},
                    {"curvature_allowance", st.curvature_allowance},
                    {"cap_move_fraction", st.cap_move_fraction},
                    {"closed_cap_fraction", st.max_move_fraction > 0 ? opt.closed_cap_fraction : 0},
                    {"cap_reach", opt.cap_reach},
                    {"toward_interpolant", opt.toward_interpolant},
                    {"keep_volume", st.keep_volume},
                    {"volume_steps", st.keep_volume ? opt.volume_steps : 0},
                    {"target_sigma_mm", st.target_sigma},
                    {"target_spacing_mm", st.target_spacing},
                    {"target_grid_voxels", st.target_grid_voxels},
                    {"target_thin", st.target_sigma > 0 ? opt.target_thin : 0},
                    {"target_steps", st.target_sigma > 0 ? opt.target_steps : 0},
                    {"remesh", st.remesh},
                    {"flip_passes", st.remesh ? opt.flip_passes : 0},
                    {"flip_max_normal_deg", st.remesh ? opt.flip_max_normal_deg : 0},
                    {"relax_steps", st.remesh ? opt.relax_steps : 0},
                    {"relax_factor", st.remesh ? opt.relax_factor : 0},
                    {"collapse_below_deg", st.remesh ? opt.collapse_below_deg : 0},
                    {"collapse_short_fraction", st.remesh ? opt.collapse_short_fraction : 0},
                    {"collapse_slack_fraction", st.remesh ? opt.collapse_slack_fraction : 0},
                    {"collapse_max_normal_deg", st.remesh ? opt.collapse_max_normal_deg : 0},
                    {"remesh_before", st.remesh && opt.remesh_before}};
  rep["mesh"] = {{"vertices_in", st.vertices_in}, {"triangles_in", st.triangles_in},
                 {"vertices_out", st.vertices_out}, {"triangles_out", st.triangles_out},
                 {"edges_split", st.edges_split}, {"edges_flipped", st.edges_flipped},
                 {"flips_undone", st.flips_undone}, {"edges_collapsed", st.edges_collapsed},
                 {"collapses_undone", st.collapses_undone}};
  rep["vertices"] = {{"fixed_on_section", st.fixed_on_section}, {"fixed_corners", st.fixed_corners},
                     {"curve", st.curve_vertices}, {"box_face", st.box_face_vertices},
                     {"free", st.free_vertices}};
  rep["moves"] = {{"max_mm", st.max_move_mm}, {"mean_mm", st.mean_move_mm},
                  {"steps_halved", st.steps_halved}, {"steps_undone", st.steps_undone},
                  {"nesting_blamed", st.nesting_blamed}, {"remesh_reverted", st.remesh_reverted},
                  {"steps_bounded", st.steps_bounded}, {"target_moves", st.target_moves},
                  {"target_missing", st.target_missing}, {"thin_held", st.thin_vertices},
                  {"winding_violations", st.winding_violations}, {"fell_back_to_input", st.fell_back}};
  rep["volume"] = {{"max_relative_change", st.max_volume_change}};
  rep["roughness"] = {{"before", st.roughness_before}, {"after", st.roughness_after}};
  rep["min_angle"] = {{"before", angles_json(st.angles_before)}, {"after", angles_json(st.angles_after)}};
  rep["stages_s"] = {{"classify", st.seconds_classify}, {"remesh", st.seconds_remesh},
                     {"smooth", st.seconds_smooth}, {"target_field", st.seconds_target},
                     {"nesting_guard", st.seconds_nesting}, {"winding_check", st.seconds_winding}};
  nlohmann::json labels = nlohmann::json::array();
  for (const sections::Label l : meshing::labels_in(r.mesh)) {
    const auto before = meshing::label_stats(meshing::extract_label_surface(m, l));
    const bool unchanged = r.stats.level == fairing::FairLevel::none;  // r.mesh is m
    const auto after = unchanged ? before : meshing::label_stats(meshing::extract_label_surface(r.mesh, l));
    labels.push_back({{"id", l}, {"volume_before_mm3", before.volume_mm3},
                      {"volume_after_mm3", after.volume_mm3}, {"area_before_mm2", before.area_mm2},
                      {"area_after_mm2", after.area_mm2}});
  }
  rep["labels"] = labels;
  return rep;
}

void warn_if_fell_back(const fairing::FairingStats& st) {
  if (st.fell_back)
    std::fprintf(stderr,
                 "xsect: warning: fairing broke the winding rule (%zu violations: a closed piece crossed another "
                 "label's surface); the unfaired mesh is written (docs/fairing.md)\n",
                 st.winding_violations);
}

std::string fairing_summary(const fairing::FairingStats& st) {
  char buf[256];
  std::snprintf(buf, sizeof buf,
                "fair %s: %zu vertices moved up to %.3g mm, roughness %.4g -> %.4g, median "
                "min-angle %.1f -> %.1f deg, remesh: %zu collapses, %zu flips",
                fairing::to_string(st.level).c_str(), st.vertices_in, st.max_move_mm,
                st.roughness_before, st.roughness_after, st.angles_before.median_deg,
                st.angles_after.median_deg, st.edges_collapsed, st.edges_flipped);
  return buf;
}

namespace {

namespace fs = std::filesystem;

struct FairArgs {
  std::string indir, outdir, sections, level = "light", formats;
  fairing::FairOptions opt;
};

/// Formats of the label files already in `dir` (label_<id>.<ext>); "stl" if none.
std::string formats_in(const fs::path& dir) {
  std::vector<std::string> found;
  for (const char* ext : {"stl", "ply", "obj", "vtp"})
    for (const auto& e : fs::directory_iterator(dir)) {
      const std::string n = e.path().filename().string();
      if (n.rfind("label_", 0) == 0 && e.path().extension() == std::string(".") + ext) {
        found.push_back(ext);
        break;
      }
    }
  std::string csv;
  for (const auto& f : found) csv += (csv.empty() ? "" : ",") + f;
  return csv.empty() ? "stl" : csv;
}

int run_fair(FairArgs a) {
  const auto t0 = std::chrono::steady_clock::now();
  const fs::path in(a.indir);
  const std::string sections_path = a.sections.empty() ? (in / "sections.json").string() : a.sections;
  if (!fs::exists(sections_path))
    throw InputError(sections_path, std::nullopt, "", "no sections file",
                     "fair a folder written by `xsect reconstruct`, or pass --sections FILE");
  a.opt.level = fairing::parse_fair_level(a.level);
  const fs::path out(a.outdir.empty() ? a.indir : a.outdir);
  make_output_folder(out.string());  // before the work
  const std::string formats_csv = a.formats.empty() ? formats_in(in) : a.formats;
  const std::vector<io::MeshFormat> formats = io::parse_mesh_formats(formats_csv);
  const sections::SectionSet s = sections::read_sections_any(sections_path);
  const meshing::InterfaceMesh m = io::read_interface_vtp((in / "interfaces.vtp").string());

  const fairing::FairingResult r = fairing::fair_interface_mesh(m, s, a.opt, stderr_progress());
  warn_if_fell_back(r.stats);
  const std::vector<std::string> written = io::write_output_meshes(fairing::without_unused_vertices(r.mesh), out.string(), formats, s.labels);
  if (fs::weakly_canonical(out) != fs::weakly_canonical(fs::path(sections_path).parent_path()) ||
      fs::path(sections_path).filename() != "sections.json")
    sections::write_sections_json(s, (out / "sections.json").string());

  nlohmann::json rep = fairing_json(m, r, a.opt);
  rep["version"] = XSECT_VERSION;
  rep["input"] = a.indir;
  rep["sections"] = sections_path;
  rep["options"]["formats"] = formats_csv;
  rep["outputs"] = written;
  rep["wall_time_s"] = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const std::string rep_path = (out / "fairing.json").string();
  std::ofstream f(rep_path, std::ios::binary);
  f << rep.dump(2) << "\n";
  if (!f) throw InputError(rep_path, std::nullopt, "", "cannot write the file");
  if (!globals().quiet)
    std::fprintf(stderr, "xsect: %s -> %s\n", fairing_summary(r.stats).c_str(), out.string().c_str());
  return 0;
}

Register reg{35, [](CLI::App& app) -> std::function<int()> {
  auto args = std::make_shared<FairArgs>();
  auto* c = app.add_subcommand("fair", "smooth a reconstruction (interface mesh) keeping "
                                       "contours, junctions and validity");
  c->footer(
      "Reads OUTDIR/interfaces.vtp and OUTDIR/sections.json (or --sections), fairs the\n"
      "interface mesh as one non-manifold mesh (vertices on known section regions fixed,\n"
      "junction curves smoothed as curves, box faces kept planar, every step checked for\n"
      "self-intersection and overlap) and writes interfaces.vtp, label_<id>.<ext> and\n"
      "fairing.json to -o OUTDIR2 (default: OUTDIR, in place). Details: docs/fairing.md.");
  c->add_option("outdir", args->indir, "folder written by `xsect reconstruct`")
      ->required()
      ->check(CLI::ExistingDirectory);
  c->add_option("-o,--output", args->outdir, "output folder (default: OUTDIR)")->check(nonempty_path());
  add_fair_options(c, args->level, args->opt);
  c->add_option("--sections", args->sections, "the sections the mesh interpolates (with its box)")
      ->check(CLI::ExistingFile);
  c->add_option("--format", args->formats, "label surface formats (default: those in OUTDIR)");
  // Default: every core of the machine, as `xsect reconstruct` (the output does not depend on it).
  args->opt.threads = std::clamp(static_cast<int>(std::thread::hardware_concurrency()), 1, 256);
  c->add_option("--threads", args->opt.threads,
                "worker threads of the fairing's guard (default: the machine's cores; the output "
                "does not depend on it)")
      ->check(CLI::Range(1, 256))
      ->capture_default_str();
  c->add_flag("-q,--quiet", globals().quiet, "no progress or notes on stderr");
  return [args] { return run_fair(*args); };
}};

}  // namespace
}  // namespace xsect::cli
