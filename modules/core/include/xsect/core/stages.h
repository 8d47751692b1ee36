#pragma once
/// xsect::core — the geometry of every stage of the reconstruction, for pictures and
/// inspection (docs/algorithm.md, `xsect reconstruct --dump-stages`). Plain types only.
#include <optional>

#include "xsect/core/reconstruct.h"
#include "xsect/meshing/polygon_soup.h"

namespace xsect::core {

struct StageDumpOptions {
  /// Time (mm of front travel) at which the fronts are dumped. Unset: 0.4 x the typical
  /// section spacing, or 2% of the box diagonal when the spacing is undefined.
  std::optional<double> front_time;
};

/// Display geometry of each stage. The exact coordinates are rounded to the nearest double
/// for display only (nothing reads them back into the core). Cell arrays hold one value per
/// polygon; "owner" is always a section index (-1..-6 = box faces x-min, x-max, y-min,
/// y-max, z-min, z-max) and "piece" an index into the affine front pieces.
///  - fronts: every input section's front {y : tau_Q(y) = front_time}, one convex polygon
///    per affine piece it crosses, normal pointing away from the section; "owner", "piece",
///    point array "arrival_time" (= front_time). Box-face fronts are left out (they would
///    hide everything else).
///  - diagram_cells: the faces of every cell of the minimization diagram, outward and
///    counter-clockwise seen from outside; "cell", "owner", "piece".
///  - label_cells: the same after the split by the extended images; "cell", "owner",
///    "piece", "label".
///  - interface_regions: the convex overlay regions between different labels, before the
///    conforming step; normal from label_back into label_front; "region", "label_front",
///    "label_back", "owner" (section of the back cell's piece).
struct StageDump {
  double front_time = 0;
  meshing::PolygonSoup fronts, diagram_cells, label_cells, interface_regions;
};

/// reconstruct(s, opt, progress) that also fills `*stages` (when not null). The dump's own
/// cost is kept out of the stage timings (stats.stages) but is in stats.seconds_total.
Reconstruction reconstruct(const sections::SectionSet& s, const ReconstructOptions& opt,
                           const Progress& progress, StageDump* stages,
                           const StageDumpOptions& dump_options = {});

}  // namespace xsect::core
