#pragma once
/// xsect::meshing label statistics for report.json: area, enclosed volume, components.
#include <cstddef>

#include "xsect/meshing/interface_mesh.h"

namespace xsect::meshing {

struct LabelStats {
  sections::Label label = 0;
  std::size_t vertices = 0, triangles = 0;
  double area_mm2 = 0;
  double volume_mm3 = 0;      ///< signed (divergence theorem), positive when oriented out
  std::size_t components = 0; ///< edge-connected components of the surface
};

LabelStats label_stats(const LabelSurface& s);

}  // namespace xsect::meshing
