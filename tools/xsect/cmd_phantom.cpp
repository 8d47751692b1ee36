// xsect phantom spheres -o DIR: four intersecting spheres (15 labels) sliced by a plane
// family, with the analytic ground truth (docs/phantoms.md). A thin binding of
// xsect::eval::SpherePhantomOptions.
#include <filesystem>
#include <iostream>
#include <memory>

#include "xsect/command.h"
#include "xsect/common/errors.h"
#include "xsect/eval/sphere_phantom.h"
#include "xsect/sections/io.h"

namespace fs = std::filesystem;

namespace {

struct PhantomArgs {
  std::string outdir;
  std::string family = "parallel";
  int count = 0, segments = 0;
  std::uint64_t seed = 1;
  CLI::Option* count_opt = nullptr;
  CLI::Option* segments_opt = nullptr;
};

int run(const PhantomArgs& a) {
  using namespace xsect::eval;
  SpherePhantomOptions opt;
  opt.planes = *parse_plane_family(a.family);  // checked by CLI::IsMember
  opt.seed = a.seed;
  if (a.count_opt->count()) opt.count = a.count;
  if (a.segments_opt->count()) opt.segments = a.segments;
  if (opt.planes == PlaneFamily::orthogonal && opt.count && *opt.count != 3)
    throw CLI::ValidationError("--count", "the orthogonal family has exactly 3 planes");

  std::error_code ec;
  fs::create_directories(a.outdir, ec);
  if (ec || !fs::is_directory(a.outdir))
    throw xsect::InputError(a.outdir, std::nullopt, "", "cannot create the output folder",
                            ec ? ec.message() : "a file of that name exists");

  const SpherePhantom ph = default_sphere_phantom();
  SpherePhantomStats st;
  const xsect::sections::SectionSet s = make_sphere_phantom_sections(ph, opt, &st);
  const std::string sections_path = (fs::path(a.outdir) / "sections.json").string();
  const std::string truth_path = (fs::path(a.outdir) / "truth.json").string();
  xsect::sections::write_sections_json(s, sections_path);
  write_truth_json(ph, truth_path);

  std::cout << "phantom spheres (" << to_string(opt.planes) << "): " << st.count
            << " sections, " << st.regions << " regions, " << st.vertices
            << " vertices, segments " << st.segments;
  if (opt.planes == PlaneFamily::oblique || opt.planes == PlaneFamily::fan)
    std::cout << ", seed " << opt.seed;
  if (st.redraws) std::cout << ", " << st.redraws << " planes redrawn";
  if (st.rounding_redraws) std::cout << " (" << st.rounding_redraws << " for rounding)";
  if (st.skipped_planes) std::cout << ", " << st.skipped_planes << " planes missed the spheres";
  std::cout << "\n  sections: " << sections_path << "\n  truth:    " << truth_path << "\n";
  return 0;
}

xsect::cli::Register reg{70, [](CLI::App& app) -> std::function<int()> {
  auto* ph = app.add_subcommand("phantom", "synthetic phantoms with ground truth");
  ph->require_subcommand(1);
  auto* sp = ph->add_subcommand(
      "spheres",
      "four mutually intersecting spheres (label = bitmask of the spheres containing a point,\n"
      "labels 1..15 'A'..'ABCD') sliced by a plane family; writes DIR/sections.json and\n"
      "DIR/truth.json (docs/phantoms.md). Families (default count, segments):\n"
      "  parallel    N equally spaced axial planes inside the object (15, 32)\n"
      "  orthogonal  three orthogonal planes through the centre (3, 64)\n"
      "  oblique     N random planes cutting the object, seeded (20, 12)\n"
      "  fan         N partial ultrasound-like fan frames (65 deg, depth 0.4-1.4 R) along a\n"
      "              tilting sweep, seeded pose jitter (14, 12)");
  auto a = std::make_shared<PhantomArgs>();
  sp->add_option("-o,--output", a->outdir, "output folder (created)")->required();
  sp->add_option("--planes", a->family, "plane family: parallel|orthogonal|oblique|fan")
      ->check(CLI::IsMember({"parallel", "orthogonal", "oblique", "fan"}))
      ->capture_default_str();
  a->count_opt = sp->add_option("--count", a->count,
                                "number of sections (default per family: 15, 3, 20, 14)")
                     ->check(CLI::Range(1, 100000));
  sp->add_option("--seed", a->seed, "random seed (oblique, fan)")->capture_default_str();
  a->segments_opt =
      sp->add_option("--segments", a->segments,
                     "polygon vertices per circle, >= 8 (default per family: 32, 64, 12, 12)")
          ->check(CLI::Range(8, 100000));
  return [a]() { return run(*a); };
}};

}  // namespace
