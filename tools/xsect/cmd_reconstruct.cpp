// `xsect reconstruct INPUT -o OUTDIR`: labelled sections -> labelled meshes + report.json.
#include <sys/resource.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <thread>
#include <nlohmann/json.hpp>

#include "xsect/command.h"
#include "xsect/fairing_report.h"
#include "xsect/labelmap.h"
#include "xsect/common/errors.h"
#include "xsect/core/reconstruct.h"
#include "xsect/core/stages.h"
#include "xsect/io/mesh_io.h"
#include "xsect/meshing/label_stats.h"
#include "xsect/sections/crossings.h"
#include "xsect/sections/io.h"
#include "xsect/sections/validate.h"

namespace xsect::cli {
namespace {

/// The command line as the kernel saw it (Linux); empty elsewhere.
std::vector<std::string> command_line() {
  std::vector<std::string> args;
  std::ifstream f("/proc/self/cmdline", std::ios::binary);
  std::string a;
  while (std::getline(f, a, '\0')) args.push_back(a);
  return args;
}

nlohmann::json point_json(const Point3& p) { return {p.x, p.y, p.z}; }

void write_text(const std::string& path, const std::string& text) {
  std::ofstream f(path, std::ios::binary);
  f << text;
  if (!f) throw InputError(path, std::nullopt, "", "cannot write the file");
}

struct ReconstructArgs {
  std::string input, outdir, formats = "stl";
  std::string labelmap;  ///< --labelmap REF (empty: none)
  std::string stages_dir;  ///< --dump-stages DIR (empty: none)
  double front_time = -1;  ///< --dump-front-time MM (< 0: default)
  core::ReconstructOptions opt;
  double margin = 0;
  std::string fair = "light";  ///< --fair none|light|full (docs/fairing.md: why light by default)
  fairing::FairOptions fair_opt;
};

int run_reconstruct(const ReconstructArgs& a, bool margin_set) {
  const auto t0 = std::chrono::steady_clock::now();
  sections::ReadNotes notes;
  sections::SectionSet s = sections::read_sections_any(a.input, &notes);
  sections::validate_sections(s, a.input, &notes);
  for (const auto& m : notes.messages) note(m);
  // Where intersecting sections disagree along their common line the exact surface is
  // pinched (docs/sections.md, "Crossing sections"): said, not repaired.
  const sections::CrossingReport crossings = sections::crossing_agreement(s);
  if (const std::string n = sections::crossing_note(crossings, s); !n.empty()) note(n);
  const std::vector<io::MeshFormat> formats = io::parse_mesh_formats(a.formats);
  // Output folders first: a bad -o must not cost a whole reconstruction.
  make_output_folder(a.outdir);
  if (!a.stages_dir.empty()) make_output_folder(a.stages_dir);

  core::ReconstructOptions opt = a.opt;
  if (margin_set) opt.margin_mm = a.margin;
  std::optional<core::StageDump> dump;
  if (!a.stages_dir.empty()) dump.emplace();
  const core::Reconstruction r = [&] {
    try {
      return core::reconstruct(s, opt, stderr_progress(), dump ? &*dump : nullptr,
                               {a.front_time >= 0 ? std::optional<double>(a.front_time) : std::nullopt});
    } catch (const InputError& e) {
      // The core sees sections, not files ("input: field 'box': nothing to reconstruct").
      if (!e.file.empty()) throw;
      throw InputError(a.input, e.section_id, e.field, e.problem, e.hint);
    }
  }();

  sections::SectionSet used = s;
  used.box = r.box.box;
  // Fairing (DESIGN.md §3 step 7) on the exact partition, against the sections as used
  // (with the box), so contours and box faces are kept.
  fairing::FairOptions fair_opt = a.fair_opt;
  fair_opt.level = fairing::parse_fair_level(a.fair);
  fair_opt.threads = a.opt.threads;  // --threads reaches the fairing's guard too
  const fairing::FairingResult faired =
      fairing::fair_interface_mesh(r.interfaces, used, fair_opt, stderr_progress());
  warn_if_fell_back(faired.stats);
  const meshing::InterfaceMesh out_mesh = fairing::without_unused_vertices(faired.mesh);  // collapsed vertices dropped

  const std::vector<std::string> written =
      io::write_output_meshes(out_mesh, a.outdir, formats, s.labels);
  const std::string sections_path = (std::filesystem::path(a.outdir) / "sections.json").string();
  sections::write_sections_json(used, sections_path);
  std::vector<std::string> stage_files;
  if (dump) {  // docs/output.md "Stage files"
    const std::pair<const char*, const meshing::PolygonSoup*> files[] = {
        {"fronts", &dump->fronts},
        {"diagram_cells", &dump->diagram_cells},
        {"label_cells", &dump->label_cells},
        {"interface_regions", &dump->interface_regions}};
    for (const auto& [name, soup] : files) {
      stage_files.push_back((std::filesystem::path(a.stages_dir) / ("stage_" + std::string(name) + ".vtp")).string());
      io::write_polygon_soup_vtp(*soup, stage_files.back());
    }
  }
  if (!a.labelmap.empty())
    write_labelmap_on_reference(out_mesh, a.labelmap,
                                (std::filesystem::path(a.outdir) / "labelmap.nrrd").string());

  nlohmann::json rep;
  rep["version"] = XSECT_VERSION;
  rep["command_line"] = command_line();
  rep["input"] = a.input;
  {
    nlohmann::json worst = nlohmann::json::array();
    for (const auto& w : crossings.worst)
      worst.push_back({{"a", s.sections[w.a].id},
                       {"b", s.sections[w.b].id},
                       {"shared_mm", w.shared_mm},
                       {"disagree_mm", w.disagree_mm},
                       {"longest_mm", w.longest_mm}});
    rep["crossings"] = {{"pairs", crossings.pairs},
                        {"pairs_disagreeing", crossings.pairs_disagreeing},
                        {"shared_mm", crossings.shared_mm},
                        {"disagree_mm", crossings.disagree_mm},
                        {"longest_mm", crossings.longest_mm},
                        {"worst", worst}};
  }
  rep["options"] = {{"margin_mm", opt.margin_mm ? nlohmann::json(*opt.margin_mm) : nlohmann::json()},
                    {"extension_speed", opt.extension_speed},
                    {"threads", opt.threads},
                    {"formats", a.formats},
                    {"fair", a.fair}};
  rep["box"] = {{"min", point_json(r.box.box.min)},
                {"max", point_json(r.box.box.max)},
                {"from_input", r.box.from_input},
                {"margin_mm", r.box.margin_mm},
                {"spacing_mm", r.box.spacing_mm}};
  const core::ReconstructStats& st = r.stats;
  rep["table1"] = {{"sections", st.sections},
                   {"input_vertices", st.input_vertices},
                   {"pieces", st.pieces},
                   {"arrangement_cells", st.diagram_cells},
                   {"label_cells", st.label_cells},
                   {"overlays", st.overlays},
                   {"output_vertices", st.output_vertices},
                   {"output_triangles", st.output_triangles},
                   {"running_time_s", st.seconds_total}};
  rep["rounding"] = {{"merged_vertices", st.rounding_merged_vertices},
                     {"repairs", st.rounding_repairs},
                     {"defects", st.rounding_defects}};
  for (const auto& d : st.rounding_defects) std::fprintf(stderr, "xsect: warning: %s\n", d.c_str());
  nlohmann::json stages = nlohmann::json::object(), stages_cpu = nlohmann::json::object();
  for (const auto& sg : st.stages) {
    stages[sg.name] = sg.seconds;
    stages_cpu[sg.name] = sg.cpu_seconds;
  }
  rep["stages_s"] = stages;
  rep["stages_cpu_s"] = stages_cpu;  // process CPU time: the meaningful number on a loaded machine
  // table1 describes the exact partition; "fairing" the step from it to the output meshes.
  rep["fairing"] = fairing_json(r.interfaces, faired, fair_opt);
  rusage ru{};
  getrusage(RUSAGE_SELF, &ru);
  rep["peak_memory_mb"] = double(ru.ru_maxrss) / 1024.0;  // ru_maxrss is in KiB on Linux
  nlohmann::json labels = nlohmann::json::array();
  for (const sections::Label l : meshing::labels_in(out_mesh)) {
    const meshing::LabelStats ls = meshing::label_stats(meshing::extract_label_surface(out_mesh, l));
    const sections::LabelInfo* info = s.find_label(l);
    labels.push_back({{"id", l},
                      {"name", info ? info->name : std::string()},
                      {"vertices", ls.vertices},
                      {"triangles", ls.triangles},
                      {"area_mm2", ls.area_mm2},
                      {"volume_mm3", ls.volume_mm3},
                      {"components", ls.components}});
  }
  rep["labels"] = labels;
  nlohmann::json outs = written;
  outs.push_back(sections_path);
  if (!a.labelmap.empty()) {
    outs.push_back((std::filesystem::path(a.outdir) / "labelmap.nrrd").string());
    rep["labelmap_reference"] = a.labelmap;
  }
  if (dump) {
    rep["stage_files"] = stage_files;
    rep["stage_front_time_mm"] = dump->front_time;
  }
  rep["outputs"] = outs;
  rep["wall_time_s"] =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  write_text((std::filesystem::path(a.outdir) / "report.json").string(), rep.dump(2) + "\n");
  if (!globals().quiet)
    std::fprintf(stderr,
                 "xsect: %zu sections, %zu pieces, %zu cells, %zu label cells, %zu triangles in "
                 "%.2f s -> %s\n",
                 st.sections, st.pieces, st.diagram_cells, st.label_cells, st.output_triangles,
                 st.seconds_total, a.outdir.c_str());
  if (!globals().quiet && fair_opt.level != fairing::FairLevel::none)
    std::fprintf(stderr, "xsect: %s\n", fairing_summary(faired.stats).c_str());
  return 0;
}

Register reg{30, [](CLI::App& app) -> std::function<int()> {
  auto args = std::make_shared<ReconstructArgs>();
  auto* rc = app.add_subcommand("reconstruct", "labelled sections -> labelled meshes");
  rc->add_option("input", args->input, "sections file (.json, .csl, .contour)")
      ->required()
      ->check(CLI::ExistingFile);
  rc->add_option("-o,--output", args->outdir, "output directory (created)")->required()->check(nonempty_path());
  auto* margin = rc->add_option("--margin", args->margin,
                                "box margin in mm (default: max(section spacing, 5% of the "
                                "data diagonal); ignored when the input gives a box)")
                     ->check(CLI::NonNegativeNumber);
  rc->add_option("--extension-speed", args->opt.extension_speed,
                 "front speed beyond known regions, in (0, 1]; 1 = the paper")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  rc->add_option("--format", args->formats, "label surface formats: stl,ply,obj,vtp")
      ->capture_default_str();
  // Default: every core of the machine (the output does not depend on the count).
  args->opt.threads = std::clamp(static_cast<int>(std::thread::hardware_concurrency()), 1, 256);
  rc->add_option("--threads", args->opt.threads,
                 "worker threads (default: the machine's cores; the output does not depend on it)")
      ->check(CLI::Range(1, 256))
      ->capture_default_str();
  rc->add_option("--labelmap", args->labelmap,
                 "also write OUTDIR/labelmap.nrrd: the labels on the grid of this 3D reference "
                 "volume (NIfTI, NRRD, MetaImage, INRIMAGE), e.g. for 3D Slicer")
      ->check(CLI::ExistingFile);
  rc->add_option("--dump-stages", args->stages_dir,
                 "also write the geometry of every stage to DIR/stage_*.vtp (fronts, diagram "
                 "cells, label cells, interface regions; docs/output.md)");
  rc->add_option("--dump-front-time", args->front_time,
                 "time (mm of travel) of the dumped fronts (default: 0.4 x section spacing)")
      ->check(CLI::NonNegativeNumber);
  add_fair_options(rc, args->fair, args->fair_opt);
  rc->add_flag("-q,--quiet", globals().quiet, "no progress or notes on stderr");
  return [args, margin] { return run_reconstruct(*args, margin->count() > 0); };
}};

}  // namespace
}  // namespace xsect::cli
