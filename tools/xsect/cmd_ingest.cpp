// xsect ingest INPUT -o sections.json: label frames with poses (a frames manifest) or a 3D
// label volume -> Sections JSON (docs/ingest.md). A thin binding of xsect::ingest::IngestOptions.
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <sstream>

#include "xsect/command.h"
#include "xsect/common/errors.h"
#include "xsect/ingest/ingest.h"
#include "xsect/ingest/plus_sequence.h"
#include "xsect/sections/io.h"
#include "xsect/sections/validate.h"

namespace {

struct IngestArgs {
  std::string input, output;
  std::string slices = "auto";
  std::string axis = "k";
  std::string plus_config;
  std::string islands_file;
  bool verbose = false;
  xsect::ingest::IngestOptions opt;
  std::int64_t unknown_value = 0;
  CLI::Option* unknown_opt = nullptr;
};

std::vector<int> parse_slices(const std::string& s) {
  std::vector<int> out;
  if (s == "auto") return out;
  std::stringstream ss(s);
  std::string item;
  while (std::getline(ss, item, ',')) {
    std::size_t pos = 0;
    int v = 0;
    try {
      v = std::stoi(item, &pos);
    } catch (const std::exception&) {
      pos = std::string::npos;
    }
    if (pos != item.size() || item.empty())
      throw CLI::ValidationError("--slices", "expected 'auto' or a list like 10,20,30, got '" + s + "'");
    out.push_back(v);
  }
  if (out.empty()) throw CLI::ValidationError("--slices", "empty list");
  return out;
}

int run(IngestArgs& a) {
  using namespace xsect;
  ingest::IngestOptions opt = a.opt;
  opt.axis = a.axis[0];
  opt.slices = parse_slices(a.slices);
  if (a.unknown_opt->count()) opt.unknown_value = std::int32_t(a.unknown_value);
  const bool plus = !a.plus_config.empty();
  const bool volume = !plus && ingest::is_label_volume_path(a.input);
  if (!plus && !volume && std::filesystem::path(a.input).extension() != ".json")
    throw InputError(a.input, std::nullopt, "", "not a frames manifest (.json) or a label volume",
                     "label volumes: .nii, .nii.gz, .nrrd, .nhdr, .mha, .mhd, .inr, .inr.gz; a PLUS "
                     "sequence needs --plus-config");
  if (!volume && (!opt.slices.empty() || a.axis != "k"))
    throw CLI::ValidationError("--slices/--axis", "only for label volumes (.nii, .nrrd, .mha, ...)");

  cli::check_output_file_folder(a.output);
  sections::ReadNotes notes;
  std::vector<ingest::MergedIsland> islands;
  sections::SectionSet s = plus     ? ingest::sections_from_plus_sequence(a.input, a.plus_config, opt, &notes, &islands)
                           : volume ? ingest::sections_from_label_volume(a.input, opt, &notes, &islands)
                                    : ingest::sections_from_frames(a.input, opt, &notes, &islands);
  sections::validate_sections(s, a.input, &notes);
  for (const auto& m : notes.messages) cli::note(m);
  sections::write_sections_json(s, a.output);
  if (!islands.empty()) {
    // Islands: a summary on stderr, every one in the list file (and on stderr with --verbose).
    const std::string list = a.islands_file.empty()
                                 ? (std::filesystem::path(a.output).replace_extension("").string() + ".islands.txt")
                                 : a.islands_file;
    std::ofstream f(list, std::ios::binary);
    for (const auto& m : islands) {
      const std::string line = a.input + ": section '" + m.section + "': " + ingest::describe(m);
      f << line << "\n";
      if (a.verbose) cli::note(line);
    }
    f.close();
    if (!f) throw InputError(list, std::nullopt, "--islands", "cannot write the island list");
    std::string summary = ingest::summarize_islands(islands);
    summary.pop_back();  // the note adds the final newline
    cli::note(summary + "\n  full list (" + std::to_string(islands.size()) + " lines): " + list);
  }
  std::size_t regions = 0;
  for (const auto& sec : s.sections) regions += sec.regions.size();
  std::cout << "ingest: " << s.sections.size() << " sections, " << s.labels.size() << " labels, "
            << regions << " regions, " << sections::count_vertices(s) << " vertices -> "
            << a.output << "\n";
  return 0;
}

xsect::cli::Register reg{20, [](CLI::App& app) -> std::function<int()> {
  auto* sc = app.add_subcommand(
      "ingest",
      "label images -> sections: a frames manifest (*.frames.json: 2D label images with\n"
      "image-to-world poses, docs/frames-json.md) or a 3D label volume (NIfTI, NRRD,\n"
      "MetaImage, INRIMAGE) sliced along one index axis (docs/ingest.md)");
  auto a = std::make_shared<IngestArgs>();
  sc->add_option("input", a->input, "frames manifest (.json) or label volume")
      ->required()
      ->check(CLI::ExistingFile);
  sc->add_option("-o,--output", a->output, "sections JSON to write")->required()->check(xsect::cli::nonempty_path());
  sc->add_option("--simplify", a->opt.trace.simplify_px,
                 "Douglas-Peucker tolerance per shared chain, pixels (0 = keep every corner)")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  sc->add_option("--simplify-known", a->opt.trace.simplify_known_px,
                 "tolerance for the known region's boundary (mask edges, ultrasound sectors), pixels; "
                 "default: twice --simplify (1), which drops the one-pixel notches of slanted mask edges (docs/ingest.md)")
      ->check(CLI::NonNegativeNumber);
  sc->add_option("--min-island", a->opt.trace.min_island_px,
                 "merge label components smaller than this many pixels into their neighbour "
                 "(reported; 0 = keep all)")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  sc->add_option("--axis", a->axis, "volume: slice axis i|j|k")
      ->check(CLI::IsMember({"i", "j", "k"}))
      ->capture_default_str();
  sc->add_option("--slices", a->slices, "volume: 'auto' (slices holding a label) or a list 10,20,30")
      ->capture_default_str();
  sc->add_option("--every", a->opt.every,
                 "keep the 1st, (N+1)th, ... of the chosen volume slices, of the manifest's frames\n"
                 "(in manifest order) or of the PLUS sequence's tracked frames")
      ->check(CLI::PositiveNumber);
  sc->add_option("--plus-config", a->plus_config,
                 "INPUT is a PLUS sequence (.igs.mha) of label frames; FILE holds the ImageToProbe "
                 "calibration (docs/ingest.md)")
      ->check(CLI::ExistingFile);
  sc->add_option("--pose-tolerance", a->opt.orthogonality_tolerance,
                 "largest |cos| between pixel axes repaired (Gram-Schmidt, noted)")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  sc->add_option("--islands", a->islands_file,
                 "file listing every island merged by --min-island, one per line (default: "
                 "OUTPUT with extension .islands.txt, written only if there are islands)");
  sc->add_flag("-v,--verbose", a->verbose, "also print every merged island on stderr (default: a summary)");
  a->unknown_opt = sc->add_option("--unknown-value", a->unknown_value,
                                  "volume / PLUS sequence: voxel value meaning 'unknown' (outside the known region)");
  return [a] { return run(*a); };
}};

}  // namespace
