// xsect slice SOURCE --planes PLANES -o DIR: simulate a scanning protocol on a known object
// (a label volume or closed labelled meshes) -> label frames, masks, DIR/frames.frames.json
// (docs/slice.md). A thin binding of xsect::ingest::SliceOptions.
#include <filesystem>
#include <iostream>
#include <memory>
#include <set>
#include <sstream>

#include "xsect/command.h"
#include "xsect/meshes.h"
#include "xsect/common/errors.h"
#include "xsect/ingest/ingest.h"
#include "xsect/ingest/slice.h"
#include "xsect/io/mesh_io.h"

namespace {

struct SliceArgs {
  std::vector<std::string> sources;
  std::string planes, output, size, labels, format = "png";
  std::string axis = "z";
  xsect::ingest::SliceOptions opt;
};

std::vector<std::int32_t> parse_labels(const std::string& s, std::size_t n) {
  std::vector<std::int32_t> out;
  std::stringstream ss(s);
  std::string item;
  while (std::getline(ss, item, ',')) {
    std::size_t pos = 0;
    long v = -1;
    try {
      v = std::stol(item, &pos);
    } catch (const std::exception&) {
      pos = std::string::npos;
    }
    if (pos != item.size() || v < 1 || v > 65535)
      throw CLI::ValidationError("--labels", "expected labels 1..65535 like 1,2,5, got '" + s + "'");
    out.push_back(std::int32_t(v));
  }
  if (out.size() != n)
    throw CLI::ValidationError("--labels", std::to_string(out.size()) + " labels for " + std::to_string(n) + " meshes");
  return out;
}

int run(SliceArgs& a) {
  using namespace xsect;
  ingest::SliceOptions opt = a.opt;
  opt.axis = a.axis[0];
  opt.family = ingest::parse_plane_family(a.planes, &opt.tracked_sequence);
  if (!a.size.empty()) {
    char x = 0;
    std::istringstream is(a.size);
    if (!(is >> opt.width >> x >> opt.height) || x != 'x' || opt.width < 1 || opt.height < 1 || !is.eof())
      throw CLI::ValidationError("--size", "expected WxH like 256x192, got '" + a.size + "'");
  }
  const bool volume = a.sources.size() == 1 && ingest::is_label_volume_path(a.sources[0]);
  if (!volume)
    for (const std::string& src : a.sources)
      if (ingest::is_label_volume_path(src))
        throw InputError(src, std::nullopt, "", "a label volume among several sources",
                         "slice one label volume, or one or more closed meshes");
  if (a.sources.size() == 1 && !volume && !io::is_surface_path(a.sources[0]))
    throw InputError(a.sources[0], std::nullopt, "", "not a label volume or a closed mesh (by its extension)",
                     "label volumes: .nii, .nii.gz, .nrrd, .nhdr, .mha, .mhd, .inr, .inr.gz; meshes: "
                     ".stl, .ply, .obj, .vtp, .off");
  if (volume && !a.labels.empty()) throw CLI::ValidationError("--labels", "only for mesh sources");
  cli::make_output_folder(a.output);  // before the sampling

  sections::ReadNotes notes;
  std::vector<ingest::FramePose> frames;
  std::vector<ingest::LabelImage2D> images;
  std::vector<sections::LabelInfo> table;
  std::set<std::int32_t> seen;
  if (volume) {
    const ingest::LabelVolume vol = ingest::read_label_volume(a.sources[0]);
    if (vol.file_dimension != 3 || vol.size[2] < 1)
      throw InputError(a.sources[0], std::nullopt, "image", "not a 3D label volume");
    frames = ingest::plan_frames(ingest::volume_bounds(vol), ingest::volume_min_spacing(vol), opt, &notes);
    for (const auto& f : frames) images.push_back(ingest::sample_volume(vol, f, a.sources[0]));
  } else {
    const std::vector<ingest::LabelledMesh> meshes = cli::read_labelled_meshes(
        a.sources, a.labels.empty() ? std::vector<std::int32_t>{} : parse_labels(a.labels, a.sources.size()));
    const Box3 b = ingest::meshes_bounds(meshes);
    frames = ingest::plan_frames(b, norm(b.max - b.min) / 200, opt, &notes);
    for (const auto& f : frames) images.push_back(ingest::sample_meshes(meshes, f));
    for (const auto& m : meshes) {
      const std::string stem = std::filesystem::path(m.name).stem().string();
      if (seen.insert(m.label).second) table.push_back({m.label, stem, {0.5, 0.5, 0.5}});
    }
  }
  // Label table: every non-zero known value, in increasing order (meshes: named by file).
  std::set<std::int32_t> values;
  for (const auto& im : images)
    for (std::size_t i = 0; i < im.labels.size(); ++i)
      if (im.labels[i] != 0 && (im.known.empty() || im.known[i])) values.insert(im.labels[i]);
  static const std::array<std::array<double, 3>, 8> palette{{{0.9, 0.2, 0.2}, {0.2, 0.7, 0.2}, {0.2, 0.4, 0.9},
                                                             {0.9, 0.7, 0.1}, {0.7, 0.3, 0.8}, {0.1, 0.8, 0.8},
                                                             {0.9, 0.5, 0.2}, {0.6, 0.6, 0.6}}};
  std::vector<sections::LabelInfo> labels;
  for (std::int32_t v : values) {
    sections::LabelInfo li{v, "label_" + std::to_string(v), palette[std::size_t(v) % palette.size()]};
    for (const auto& t : table)
      if (t.id == v) li.name = t.name;
    labels.push_back(li);
  }
  const auto res = ingest::write_frames(frames, images, labels, a.output, a.format, &notes);
  for (const auto& m : notes.messages) cli::note(m);
  std::cout << "slice: " << res.frames_written << " frames (" << res.frames_skipped << " skipped), "
            << (frames.empty() ? 0 : frames[0].width) << "x" << (frames.empty() ? 0 : frames[0].height)
            << " px at " << (frames.empty() ? 0.0 : norm(frames[0].col_step)) << " mm, " << res.known_pixels
            << " known px, " << res.labelled_pixels << " labelled px, " << labels.size() << " labels -> "
            << res.manifest << "\n";
  return 0;
}

xsect::cli::Register reg{15, [](CLI::App& app) -> std::function<int()> {
  auto* sc = app.add_subcommand(
      "slice",
      "simulate a scanning protocol on a known object: a label volume (NIfTI, NRRD, MetaImage,\n"
      "INRIMAGE) or closed labelled meshes (STL, PLY, OBJ, VTP, OFF) -> label frames, masks\n"
      "and DIR/frames.frames.json for `xsect ingest` (docs/slice.md)");
  auto a = std::make_shared<SliceArgs>();
  sc->add_option("source", a->sources, "one label volume, or closed meshes (label = file order or --labels)")
      ->required()
      ->check(CLI::ExistingFile);
  sc->add_option("--planes", a->planes, "parallel | orthogonal | oblique | fan | tracked:SEQ.igs.mha")->required();
  sc->add_option("-o,--output", a->output, "output directory")->required()->check(xsect::cli::nonempty_path());
  sc->add_option("--count", a->opt.count, "planes (parallel, oblique) or fan frames")->capture_default_str();
  sc->add_option("--seed", a->opt.seed, "oblique: random seed")->capture_default_str();
  sc->add_option("--axis", a->axis, "parallel: stack axis; fan: probe direction (x|y|z, world LPS)")
      ->check(CLI::IsMember({"x", "y", "z"}))
      ->capture_default_str();
  sc->add_option("--spacing", a->opt.spacing_mm,
                 "pixel spacing, mm (default: the volume's smallest spacing, or 1/200 of the meshes' diagonal)")
      ->check(CLI::PositiveNumber);
  sc->add_option("--size", a->size, "frame size WxH in pixels (default: cover the object's cross-section)");
  sc->add_option("--labels", a->labels, "meshes: label of each mesh, e.g. 1,2 (default 1, 2, ... by file order)");
  sc->add_option("--format", a->format, "label image format")->check(CLI::IsMember({"png", "nrrd"}))->capture_default_str();
  sc->add_option("--fan-angle", a->opt.fan_half_angle_deg, "fan: half opening angle, degrees")
      ->check(CLI::Range(1.0, 89.0))
      ->capture_default_str();
  sc->add_option("--sweep", a->opt.fan_sweep_deg, "fan: total tilt of the sweep, degrees")
      ->check(CLI::Range(0.0, 170.0))
      ->capture_default_str();
  sc->add_option("--plus-config", a->opt.plus_config, "tracked: calibration JSON (docs/ingest.md, PLUS sequences)")
      ->check(CLI::ExistingFile);
  return [a] { return run(*a); };
}};

}  // namespace
