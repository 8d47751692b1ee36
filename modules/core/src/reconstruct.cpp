// xsect::core::reconstruct: fronts -> minimization diagram -> interfaces -> conforming mesh.
#include <algorithm>
#include <chrono>
#include <cmath>

#include "internal/conform_mesh.h"
#include "internal/diagram_build.h"
#include "internal/diagram_reconstruct.h"
#include "internal/interfaces_overlay.h"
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

void reconstruct_from_pieces(const std::vector<Piece>& pieces, const Box3& box,
                             const ReconstructOptions& opt, const Progress& progress,
                             Reconstruction& out) {
  StageClock clock(out.stats);
  const int threads = std::max(1, opt.threads);
  Diagram d = build_diagram(pieces, box, threads, progress);
  out.stats.pieces = d.pieces_used;
  out.stats.diagram_cells = d.cells.size();
  out.stats.label_cells = d.cells.size();  // pieces are label-uniform (pieces.h)
  clock.lap("diagram");
  std::vector<InterfaceRegion> regions =
      compute_interfaces(d, pieces, threads, &out.stats.overlays, progress);
  clock.lap("interfaces");
  out.interfaces = conform_mesh(regions, d.planes, threads, progress);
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
  const std::vector<internal::Piece> pieces = internal::build_pieces(s, out.box, opt);
  out.stats.stages.push_back(
      {"pieces", std::chrono::duration<double>(std::chrono::steady_clock::now() - tp).count()});
  progress("pieces", 1.0);
  internal::reconstruct_from_pieces(pieces, out.box.box, opt, progress, out);
  out.stats.seconds_total =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return out;
}

}  // namespace xsect::core
