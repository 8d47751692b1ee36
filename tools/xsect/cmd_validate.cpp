// xsect validate OUTDIR [--sections FILE]: checks a reconstruction folder (docs/output.md).
#include <filesystem>
#include <iostream>

#include "xsect/command.h"
#include "xsect/eval/validate_output.h"
#include "xsect/io/mesh_io.h"

namespace {

struct ValidateArgs {
  std::string outdir, sections;
};

xsect::cli::Register reg{40, [](CLI::App& app) -> std::function<int()> {
  auto args = std::make_shared<ValidateArgs>();
  auto* c = app.add_subcommand("validate", "check a reconstruction folder (closed, oriented, "
                                           "no self-intersection or overlap, interpolation)");
  c->footer(
      "Reads OUTDIR/interfaces.vtp and every OUTDIR/label_<id>.(vtp|stl|ply|obj). Checks each\n"
      "label surface (closed, oriented, no self-intersection, positive volume), the interface\n"
      "mesh (no zero-area triangles, no overlapping triangles, front != back), that the label\n"
      "files agree with the interface mesh and, with --sections, that every input contour\n"
      "edge between two labels inside a known region lies on mesh edges. Prints one line per\n"
      "problem and a summary; exit 0 when valid, 1 otherwise. Details: docs/output.md.");
  c->add_option("outdir", args->outdir, "folder written by `xsect reconstruct`")
      ->required()
      ->check(CLI::ExistingDirectory);
  c->add_option("--sections", args->sections, "the input sections (.json, .csl, .contour)")
      ->check(CLI::ExistingFile);
  return [args] {
    const xsect::eval::ValidationResult r =
        xsect::eval::validate_output_dir(args->outdir, args->sections);
    for (const auto& i : r.issues)
      std::cout << i.check << ": " << i.where << ": " << i.message << "\n";
    if (!r.ok()) {
      std::cout << "INVALID: " << r.issues.size() << " problem" << (r.issues.size() == 1 ? "" : "s")
                << "\n";
      return 1;
    }
    const auto m = xsect::io::read_interface_vtp(
        (std::filesystem::path(args->outdir) / "interfaces.vtp").string());
    std::cout << "valid: " << xsect::meshing::labels_in(m).size() << " labels, "
              << m.triangles.size() << " triangles"
              << (args->sections.empty() ? "" : ", contours interpolated") << "\n";
    return 0;
  };
}};

}  // namespace
