// xsect::core::reconstruct: fronts -> minimization diagram -> interfaces -> conforming mesh.
#include <algorithm>
#include <chrono>
#include <cmath>

#include "internal/conform_mesh.h"
#include "internal/diagram_build.h"
#include "internal/diagram_reconstruct.h"
#include "internal/interfaces_overlay.h"
#include "internal/label_cells.h"
#include "internal/pieces.h"
#include "xsect/common/errors.h"
#include "xsect/core/reconstruct.h"

namespace xsect::core {
namespace internal {
namespace {

class StageClock {
 public:
  explicit StageClock(ReconstructStats& s) : stats_(s), t_(std::chrono::steady_clock::now()) {}
  void lap(const char* name) {
    const auto now = std::chrono::steady_clock::now();
    stats_.stages.push_back({name, std::chrono::duration<double>(now - t_).count()});
    t_ = now;
  }

 private:
  ReconstructStats& stats_;
  std::chrono::steady_clock::time_point t_;
};

}  // namespace

void reconstruct_from_pieces(const std::vector<Piece>& pieces,
                             const std::vector<ExtendedImage>& images, const Box3& box,
                             const ReconstructOptions& opt, const Progress& progress,
                             Reconstruction& out) {
  StageClock clock(out.stats);
  const int threads = std::max(1, opt.threads);
  Diagram d = build_diagram(pieces, box, threads, progress);
  out.stats.pieces = d.pieces_used;
  out.stats.diagram_cells = d.cells.size();
  clock.lap("diagram");
  split_label_cells(d, pieces, images, threads);
  out.stats.label_cells = d.cells.size();
  clock.lap("labels");
  std::vector<InterfaceRegion> regions =
      compute_interfaces(d, pieces, threads, &out.stats.overlays, progress);
  clock.lap("interfaces");
  RoundingReport rounding;
  std::vector<std::optional<K::Plane_3>> section_planes(images.size());
  std::vector<K::Point_3> contour_vertices;
  for (std::size_t i = 0; i < images.size(); ++i)
    if (!images[i].empty()) {
      section_planes[i] = images[i].plane;
      contour_vertices.insert(contour_vertices.end(), images[i].contour_vertices.begin(),
                              images[i].contour_vertices.end());
    }
  out.interfaces =
      conform_mesh(regions, d.planes, threads, progress, &rounding, section_planes, contour_vertices);
  out.stats.rounding_merged_vertices = rounding.merged_vertices;
  out.stats.rounding_repairs = rounding.repairs;
  out.stats.rounding_defects = std::move(rounding.defects);
  out.stats.output_vertices = out.interfaces.vertices.size();
  out.stats.output_triangles = out.interfaces.triangles.size();
  clock.lap("conform");
}

}  // namespace internal

Reconstruction reconstruct(const sections::SectionSet& s, const ReconstructOptions& opt,
                           const Progress& progress) {
  const auto t0 = std::chrono::steady_clock::now();
  if (!(opt.extension_speed > 0) || !std::isfinite(opt.extension_speed))
    throw InputError("", std::nullopt, "extension-speed", "must be a positive number");
  if (opt.threads < 1)
    throw InputError("", std::nullopt, "threads", "must be at least 1");
  Reconstruction out;
  out.stats.sections = s.sections.size();
  out.stats.input_vertices = sections::count_vertices(s);
  out.box = resolve_box(s, opt);
  progress("pieces", 0.0);
  const auto tp = std::chrono::steady_clock::now();
  const internal::FrontPieces fp = internal::build_pieces(s, out.box, opt);
  out.stats.stages.push_back(
      {"pieces", std::chrono::duration<double>(std::chrono::steady_clock::now() - tp).count()});
  progress("pieces", 1.0);
  internal::reconstruct_from_pieces(fp.pieces, fp.images, out.box.box, opt, progress, out);
  out.stats.seconds_total =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return out;
}

}  // namespace xsect::core
