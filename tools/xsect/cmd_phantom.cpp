// xsect phantom spheres -o DIR: four intersecting spheres (15 labels) sliced by a plane
// family, with the analytic ground truth (docs/phantoms.md). A thin binding of
// xsect::eval::SpherePhantomOptions.
// xsect phantom shells -o DIR: nested ellipsoid shells as a label volume (truth.nrrd), to be
// sliced by `xsect slice` (the 10-slice parallel stack, docs/phantoms.md).
#include <cmath>
#include <filesystem>
#include <iostream>
#include <memory>

#include "xsect/command.h"
#include "xsect/common/errors.h"
#include "xsect/eval/sphere_phantom.h"
#include "xsect/sections/io.h"
#if __has_include("xsect/ingest/label_image_io.h")
#include "xsect/ingest/label_image_io.h"
#define XSECT_HAVE_INGEST 1
#endif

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

  xsect::cli::make_output_folder(a.outdir);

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

#ifdef XSECT_HAVE_INGEST
/// Nested ellipsoid shells: label k (k = 1..3) is inside ellipsoid k and outside ellipsoid
/// k + 1; 0 outside ellipsoid 1. Ellipsoid k has semi-axes a_k (mm), centre c_k, and is turned
/// by 20 degrees about z and 10 degrees about x (no axis aligned with the grid or with an
/// axial/sagittal stack); the inner ones are off-centre so the shells have uneven thickness.
/// Sampled at voxel centres of a `spacing` mm grid covering the outer ellipsoid + 2 mm.
xsect::ingest::LabelVolume shell_phantom_volume(double spacing) {
  struct Ell { xsect::Point3 c; double a, b, cz; };
  const Ell e[3] = {{{0, 0, 0}, 40, 28, 24}, {{3, -2, 1.5}, 29, 19, 16}, {{6, -3, 3}, 16, 10, 9}};
  const double kz = 20 * M_PI / 180, kx = 10 * M_PI / 180;
  auto local = [&](const xsect::Point3& p) {  // world -> ellipsoid frame (inverse rotation)
    const double x1 = std::cos(kz) * p.x + std::sin(kz) * p.y, y1 = -std::sin(kz) * p.x + std::cos(kz) * p.y;
    return xsect::Point3{x1, std::cos(kx) * y1 + std::sin(kx) * p.z, -std::sin(kx) * y1 + std::cos(kx) * p.z};
  };
  auto inside = [&](const Ell& q, const xsect::Point3& p) {
    const xsect::Point3 l = local(p - q.c);
    return l.x * l.x / (q.a * q.a) + l.y * l.y / (q.b * q.b) + l.z * l.z / (q.cz * q.cz) < 1;
  };
  // World box: the outer ellipsoid's axis-aligned bounding box + 2 mm (half-extent along world
  // axis i = sqrt(sum_j (R_ij a_j)^2), R = ellipsoid frame -> world, R^T = `local`), so
  // `xsect slice --count N` puts its N slab-centre planes through the object.
  const xsect::Point3 r0 = local({1, 0, 0}), r1 = local({0, 1, 0}), r2 = local({0, 0, 1});
  auto half_extent = [&](const xsect::Point3& r) {
    return std::sqrt(r.x * r.x * e[0].a * e[0].a + r.y * r.y * e[0].b * e[0].b + r.z * r.z * e[0].cz * e[0].cz);
  };
  const double h[3] = {half_extent(r0) + 2, half_extent(r1) + 2, half_extent(r2) + 2};
  xsect::ingest::LabelVolume v;
  for (int a = 0; a < 3; ++a) v.size[a] = static_cast<int>(std::ceil(2 * h[a] / spacing));
  v.spacing = {spacing, spacing, spacing};
  v.origin = {-h[0] + spacing / 2, -h[1] + spacing / 2, -h[2] + spacing / 2};
  const int nx = v.size[0], ny = v.size[1], nz = v.size[2];
  v.values.assign(std::size_t(nx) * ny * nz, 0);
  for (int k = 0; k < nz; ++k)
    for (int j = 0; j < ny; ++j)
      for (int i = 0; i < nx; ++i) {
        const xsect::Point3 p{v.origin.x + i * spacing, v.origin.y + j * spacing, v.origin.z + k * spacing};
        std::int32_t l = 0;
        for (int q = 0; q < 3 && inside(e[q], p); ++q) l = q + 1;
        v.values[std::size_t(i) + std::size_t(nx) * (std::size_t(j) + std::size_t(ny) * k)] = l;
      }
  return v;
}

int run_shells(const std::string& outdir, double spacing) {
  xsect::cli::make_output_folder(outdir);
  const xsect::ingest::LabelVolume v = shell_phantom_volume(spacing);
  const std::string path = (fs::path(outdir) / "truth.nrrd").string();
  xsect::ingest::write_label_volume(v, path);
  std::cout << "phantom shells: 3 labels (nested ellipsoid shells), " << v.size[0] << " x " << v.size[1] << " x " << v.size[2] << " voxels at "
            << spacing << " mm\n  truth: " << path << "\n  next:  xsect slice " << path
            << " --planes parallel --count 10 -o FRAMES; xsect ingest FRAMES/frames.frames.json -o "
               "sections.json\n";
  return 0;
}
#endif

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
  sp->add_option("-o,--output", a->outdir, "output folder (created)")->required()->check(xsect::cli::nonempty_path());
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
#ifdef XSECT_HAVE_INGEST
  auto* sh = ph->add_subcommand(
      "shells",
      "three nested ellipsoid shells (labels 1 outer shell, 2 middle shell, 3 core; tilted,\n"
      "off-centre) as a label volume DIR/truth.nrrd, to slice with `xsect slice` and score\n"
      "with `xsect evaluate --truth DIR/truth.nrrd` (docs/phantoms.md)");
  auto out = std::make_shared<std::string>();
  auto spacing = std::make_shared<double>(1.0);
  sh->add_option("-o,--output", *out, "output folder (created)")->required()->check(xsect::cli::nonempty_path());
  sh->add_option("--spacing", *spacing, "voxel size, mm")->check(CLI::Range(0.1, 10.0))->capture_default_str();
  auto* sp_ptr = sp;
  return [a, sp_ptr, out, spacing]() { return sp_ptr->parsed() ? run(*a) : run_shells(*out, *spacing); };
#else
  return [a]() { return run(*a); };
#endif
}};

}  // namespace
