// xsect convert IN OUT: read any supported sections input, validate it, write sections JSON.
#include "xsect/command.h"
#include "xsect/sections/crossings.h"
#include "xsect/sections/io.h"
#include "xsect/sections/validate.h"

namespace {

struct ConvertArgs {
  std::string in, out;
  xsect::sections::ValidateOptions validate;
};

xsect::cli::Register reg{10, [](CLI::App& app) -> std::function<int()> {
  auto args = std::make_shared<ConvertArgs>();
  auto* c = app.add_subcommand(
      "convert",
      "sections (.json, .csl, .contour) -> validated sections JSON v1 (docs/sections-json.md)");
  c->footer(
      "Reads IN by its extension: .json (xsect sections JSON v1), .csl (CSLC contour sets),\n"
      ".contour (CycleGrouping labelled edge graphs). Validates exactly (docs/sections.md):\n"
      "repairs (duplicate vertices, ring orientation, slightly non-orthonormal axes) are\n"
      "printed as notes; anything else wrong is an error (exit 1) naming file, section and\n"
      "field. Where crossing sections disagree along their common line, a note says how much\n"
      "(docs/sections.md, Crossing sections). OUT is written atomically (temporary file, then rename).\n");
  c->add_option("input", args->in, "input sections file (.json, .csl, .contour)")
      ->required()
      ->check(CLI::ExistingFile);
  c->add_option("output", args->out, "output sections JSON file")->required()->check(xsect::cli::nonempty_path());
  c->add_option("--axis-repair-tolerance", args->validate.axis_repair_tolerance,
                "largest | |u|-1 |, | |v|-1 |, |cos(u,v)| re-orthonormalised instead of refused")
      ->capture_default_str()
      ->check(CLI::NonNegativeNumber);
  return [args] {
    xsect::cli::check_output_file_folder(args->out);
    xsect::sections::ReadNotes notes;
    auto s = xsect::sections::read_sections_any(args->in, &notes);
    xsect::sections::validate_sections(s, args->in, &notes, args->validate);
    for (const auto& m : notes.messages) xsect::cli::note(m);
    if (const std::string n = xsect::sections::crossing_note(xsect::sections::crossing_agreement(s), s); !n.empty())
      xsect::cli::note(n);
    xsect::sections::write_sections_json(s, args->out);
    xsect::cli::note("wrote " + args->out + ": " + std::to_string(s.sections.size()) + " sections, " +
                     std::to_string(s.labels.size()) + " labels, " +
                     std::to_string(xsect::sections::count_vertices(s)) + " vertices");
    return 0;
  };
}};

}  // namespace
