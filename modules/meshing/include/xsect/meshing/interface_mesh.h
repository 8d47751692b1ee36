#pragma once
/// xsect::meshing — the output representation: one non-manifold interface mesh whose
/// triangles carry the labels on their two sides, and the per-label closed surfaces
/// derived from it (DESIGN.md §3 steps 5–6). Doubles only, after exact welding.
#include <array>
#include <cstdint>
#include <vector>

#include "xsect/common/geometry.h"
#include "xsect/sections/section_set.h"

namespace xsect::meshing {

using sections::Label;
using Tri = std::array<std::int32_t, 3>;

/// Triangle (a, b, c): its normal (b-a)x(c-a) points from label_back into label_front.
struct InterfaceMesh {
  std::vector<Point3> vertices;
  std::vector<Tri> triangles;
  std::vector<Label> label_front, label_back;  ///< per triangle; they always differ
  /// Provenance per triangle (STYLE.md §6): index of the section whose front owns the
  /// cell on the back side; -1..-6 = box faces. Empty when not known (e.g. read back).
  std::vector<std::int32_t> owner;
};

/// A closed, consistently oriented triangle surface of one label (normals point out).
struct LabelSurface {
  Label label = 0;
  std::vector<Point3> vertices;
  std::vector<Tri> triangles;
};

/// Extracts the surface of label `l`: every triangle with `l` on one side, oriented so the
/// normal points away from `l`; unused vertices dropped. O(#triangles).
LabelSurface extract_label_surface(const InterfaceMesh& m, Label l);

/// Labels present in the mesh other than 0, sorted.
std::vector<Label> labels_in(const InterfaceMesh& m);

}  // namespace xsect::meshing
