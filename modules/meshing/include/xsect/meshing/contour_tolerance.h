#pragma once
/// xsect::meshing — the one distance within which a mesh vertex counts as lying on an input
/// contour: a fixed fraction of the diagonal of all mesh vertices and contour points (world).
/// The validator's interpolation check uses it, and fairing fixes every vertex that close to
/// a known region, so both judge "on the contour" identically.
#include <optional>

#include "xsect/meshing/interface_mesh.h"
#include "xsect/sections/section_set.h"

namespace xsect::meshing {

/// The fraction of the diagonal (docs/output.md, interpolation check).
constexpr double kContourMatchRelative = 1e-9;

/// Diagonal of the bounding box of `m`'s vertices and every region ring point of `s` mapped
/// to the world; nullopt when there is no point at all. O(V + contour points).
std::optional<double> contour_bbox_diagonal(const InterfaceMesh& m, const sections::SectionSet& s);

}  // namespace xsect::meshing
