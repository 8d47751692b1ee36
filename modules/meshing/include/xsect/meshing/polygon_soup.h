#pragma once
/// xsect::meshing — a polygon soup with named per-polygon and per-point attributes: the
/// plain-double display form of the reconstruction's intermediate stages (fronts, diagram
/// cells, label cells, interface regions; core::StageDump), written as VTP by xsect::io and
/// drawn by xsect::render. Display data only: the core converts its exact geometry to double
/// for it and never reads it back.
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "xsect/common/geometry.h"

namespace xsect::meshing {

struct PolygonSoup {
  std::vector<Point3> vertices;
  /// Each polygon: >= 3 vertex indices, planar, counter-clockwise seen from the side its
  /// normal points to (for a cell: seen from outside the cell).
  std::vector<std::vector<std::int32_t>> polygons;
  /// Named integer arrays, one value per polygon (e.g. "cell", "owner", "label").
  std::vector<std::pair<std::string, std::vector<std::int32_t>>> cell_arrays;
  /// Named double arrays, one value per vertex (e.g. "arrival_time").
  std::vector<std::pair<std::string, std::vector<double>>> point_arrays;

  /// The cell array `name`, or nullptr.
  const std::vector<std::int32_t>* cell_array(const std::string& name) const {
    for (const auto& a : cell_arrays)
      if (a.first == name) return &a.second;
    return nullptr;
  }
  /// The cell array `name`, created empty if missing. The reference is invalidated by the
  /// next array created.
  std::vector<std::int32_t>& add_cell_array(const std::string& name) {
    for (auto& a : cell_arrays)
      if (a.first == name) return a.second;
    cell_arrays.emplace_back(name, std::vector<std::int32_t>{});
    return cell_arrays.back().second;
  }
  const std::vector<double>* point_array(const std::string& name) const {
    for (const auto& a : point_arrays)
      if (a.first == name) return &a.second;
    return nullptr;
  }
  /// The point array `name`, created empty if missing.
  std::vector<double>& add_point_array(const std::string& name) {
    for (auto& a : point_arrays)
      if (a.first == name) return a.second;
    point_arrays.emplace_back(name, std::vector<double>{});
    return point_arrays.back().second;
  }
};

}  // namespace xsect::meshing
