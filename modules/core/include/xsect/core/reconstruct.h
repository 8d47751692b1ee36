#pragma once
/// xsect::core — the reconstruction (DESIGN.md §2–§3 steps 1–6): fronts of all sections
/// and the box faces, their exact minimization diagram, label cells, interfaces and a
/// conforming welded interface mesh. One entry point; plain types only (CGAL in src/).
#include <cstddef>
#include <optional>
#include <string>
#include <vector>

#include "xsect/common/geometry.h"
#include "xsect/common/progress.h"
#include "xsect/meshing/interface_mesh.h"
#include "xsect/sections/section_set.h"

namespace xsect::core {

struct ReconstructOptions {
  /// --margin MM. Unset: max(typical section spacing, 5% of the data diagonal) (DESIGN §2).
  /// Ignored when the input gives a box.
  std::optional<double> margin_mm;
  /// --extension-speed W: front speed beyond the known region; 1 = the paper exactly.
  /// 0.5: +0.02 mean Dice on fan sweeps, never lower smallest-label Dice (DESIGN §2).
  double extension_speed = 0.5;
  /// --threads N (1 = serial).
  int threads = 1;
};

/// The box actually used (written to report.json and to the output sections.json).
struct ResolvedBox {
  Box3 box;
  bool from_input = false;  ///< the input gave the box
  double margin_mm = 0;     ///< margin used (0 when from_input)
  double spacing_mm = 0;    ///< typical section spacing d (DESIGN §2), 0 if undefined
};

/// DESIGN §2 box rule. Throws InputError if there is no data and no box.
ResolvedBox resolve_box(const sections::SectionSet& s, const ReconstructOptions& opt = {});

struct StageTiming {
  std::string name;
  double seconds = 0;      ///< wall clock
  double cpu_seconds = 0;  ///< CPU time of the process (all threads) during the stage
};

/// The columns of the paper's Table 1, plus per-stage timings.
struct ReconstructStats {
  std::size_t sections = 0;        ///< input sections (box faces not counted)
  std::size_t input_vertices = 0;
  std::size_t pieces = 0;          ///< affine front pieces inserted (box faces included)
  std::size_t diagram_cells = 0;   ///< cells of the minimization diagram (after merging)
  std::size_t label_cells = 0;     ///< diagram cells split by the extended images (step 3), merged
  std::size_t overlays = 0;        ///< planes on which an overlay was computed
  std::size_t output_vertices = 0, output_triangles = 0;
  /// Rounding to double (no tolerance): vertices whose doubles coincide are merged; then each
  /// triangle is checked exactly on its doubles (degenerate, or flipped against its exact
  /// plane). `rounding_repairs` counts local repairs; what could not be repaired is listed
  /// in `rounding_defects` (one line each; also in report.json and on stderr).
  std::size_t rounding_merged_vertices = 0;
  std::size_t rounding_repairs = 0;
  std::vector<std::string> rounding_defects;
  double seconds_total = 0;
  std::vector<StageTiming> stages;
};

struct Reconstruction {
  meshing::InterfaceMesh interfaces;
  ResolvedBox box;
  ReconstructStats stats;
};

/// \pre `s` passed sections::validate_sections.
Reconstruction reconstruct(const sections::SectionSet& s, const ReconstructOptions& opt = {},
                           const Progress& progress = {});

}  // namespace xsect::core
