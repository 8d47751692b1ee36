// xsect::core::reconstruct: fronts -> minimization diagram -> interfaces -> conforming mesh.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <ctime>

#include "internal/cell_merge.h"
#include "internal/conform_mesh.h"
#include "internal/diagram_build.h"
#include "internal/diagram_parallel.h"
#include "internal/diagram_reconstruct.h"
#include "internal/interfaces_overlay.h"
#include "internal/label_cells.h"
#include "internal/pieces.h"
#include "internal/stage_dump.h"
#include "xsect/common/errors.h"
#include "xsect/core/reconstruct.h"
#include "xsect/core/stages.h"

namespace xsect::core {
namespace internal {
namespace {

/// CPU time of the whole process (all threads), seconds.
double process_cpu_seconds() {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return double(ts.tv_sec) + 1e-9 * double(ts.tv_nsec);
}

class StageClock {
 public:
  explicit StageClock(ReconstructStats& s)
      : stats_(s), t_(std::chrono::steady_clock::now()), cpu_(process_cpu_seconds()) {}
  void lap(const char* name) {
    const auto now = std::chrono::steady_clock::now();
    const double cpu = process_cpu_seconds();
    stats_.stages.push_back({name, std::chrono::duration<double>(now - t_).count(), cpu - cpu_});
    t_ = now;
    cpu_ = cpu;
  }
  /// Restarts the lap (time spent since the last lap belongs to no stage).
  void skip() { t_ = std::chrono::steady_clock::now(); }

 private:
  ReconstructStats& stats_;
  std::chrono::steady_clock::time_point t_;
  double cpu_;
};

}  // namespace

void reconstruct_from_pieces(const std::vector<Piece>& pieces,
                             const std::vector<ExtendedImage>& images, const Box3& box,
                             const ReconstructOptions& opt, const Progress& progress,
                             Reconstruction& out, StageDump* stages,
                             const std::vector<int>& section_order) {
  StageClock clock(out.stats);
  const int threads = std::max(1, opt.threads);
  Diagram d = build_diagram(pieces, images, box, threads, progress, section_order);
  out.stats.pieces = d.pieces_used;
  out.stats.diagram_cells = d.cells.size();
  clock.lap("diagram");
  if (stages) {
    stages->diagram_cells = dump_cells(d, pieces, false);
    clock.skip();
  }
  split_label_cells(d, pieces, images, threads);
  {
    // Same-label neighbours of one owner with a convex union become one cell (the image
    // prisms split cells along every edge of the convex image polygons, most of them
    // between polygons of one label).
    const ConvexPolyhedron box_poly = make_box_polyhedron(box, d.planes);
    d.merges += merge_cells(d.cells, box_poly, d.planes, threads).merges;
  }
  out.stats.label_cells = d.cells.size();
  clock.lap("labels");
  if (stages) {
    stages->label_cells = dump_cells(d, pieces, true);
    clock.skip();
  }
  std::vector<InterfaceRegion> regions =
      compute_interfaces(d, pieces, threads, &out.stats.overlays, progress);
  {
    // The cells are not needed after the overlay: freed here, on the pool (their lazy
    // points live on in the regions that hold them), instead of serially when `d` goes out
    // of scope after conform, and before conform's own tables grow the peak.
    parallel_for(d.cells.size(), threads, [&](std::size_t i) { d.cells[i] = DiagramCell(); });
    d.cells = std::vector<DiagramCell>();
  }
  clock.lap("interfaces");
  if (stages) {
    stages->interface_regions = dump_regions(regions);
    clock.skip();
  }
  RoundingReport rounding;
  // Per plane of the table: the planes of the sections with an image prism on it.
  std::vector<std::vector<const K::Plane_3*>> keep_planes(d.planes.size());
  for (std::size_t id = 0; id < d.prism_sections.size(); ++id)
    for (int sec : d.prism_sections[id]) keep_planes[id].push_back(&images[std::size_t(sec)].plane);
  std::vector<K::Point_3> contour_vertices;
  std::vector<std::size_t> contour_ring_ends;
  for (std::size_t i = 0; i < images.size(); ++i)
    if (!images[i].empty()) {
      const std::size_t base = contour_vertices.size();
      contour_vertices.insert(contour_vertices.end(), images[i].contour_vertices.begin(),
                              images[i].contour_vertices.end());
      for (std::size_t e : images[i].contour_ring_ends) contour_ring_ends.push_back(base + e);
    }
  out.interfaces = conform_mesh(regions, d.planes, threads, progress, &rounding, keep_planes,
                                contour_vertices, contour_ring_ends);
  // The regions (and with them most lazy points) are freed on the pool too.
  parallel_for(regions.size(), threads, [&](std::size_t i) { regions[i] = InterfaceRegion(); });
  regions = std::vector<InterfaceRegion>();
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
  return reconstruct(s, opt, progress, nullptr);
}

Reconstruction reconstruct(const sections::SectionSet& s, const ReconstructOptions& opt,
                           const Progress& progress, StageDump* stages,
                           const StageDumpOptions& dump_options) {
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
  const double cp = internal::process_cpu_seconds();
  const internal::FrontPieces fp = internal::build_pieces(s, out.box, opt);
  out.stats.stages.push_back(
      {"pieces", std::chrono::duration<double>(std::chrono::steady_clock::now() - tp).count(),
       internal::process_cpu_seconds() - cp});
  progress("pieces", 1.0);
  if (stages) {
    *stages = StageDump{};
    const Box3& b = out.box.box;
    const double diagonal = norm(b.max - b.min);
    stages->front_time = dump_options.front_time ? *dump_options.front_time
                         : out.box.spacing_mm > 0 ? 0.4 * out.box.spacing_mm
                                                  : 0.02 * diagonal;
    if (!(stages->front_time >= 0) || !std::isfinite(stages->front_time))
      throw InputError("", std::nullopt, "front-time", "must be a non-negative number");
    stages->fronts = internal::dump_fronts(fp.pieces, b, stages->front_time);
  }
  internal::reconstruct_from_pieces(fp.pieces, fp.images, out.box.box, opt, progress, out,
                                    stages);
  out.stats.seconds_total =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return out;
}

}  // namespace xsect::core
