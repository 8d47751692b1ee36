// Display geometry of the stages (internal/stage_dump.h). Exact -> double here is for
// pictures only, never read back: the midpoint of each coordinate's current interval
// approximation. Deliberately not CGAL::to_double, which forces the exact evaluation of
// numbers whose interval is wide: that would tighten approximations the later stages'
// filters see, and the dump must not change the reconstruction (tests/cli/stages_test.cpp).
#include "internal/stage_dump.h"

namespace xsect::core::internal {
namespace {

Point3 to_display(const K::Point_3& p) {
  auto mid = [](const auto& x) { return CGAL::to_double(x.approx()); };
  return {mid(p.x()), mid(p.y()), mid(p.z())};
}

/// Appends the polygon `loop` (exact points) as new soup vertices; returns nothing.
void add_polygon(meshing::PolygonSoup& s, const std::vector<K::Point_3>& loop) {
  std::vector<std::int32_t> ids;
  ids.reserve(loop.size());
  for (const auto& p : loop) {
    ids.push_back(static_cast<std::int32_t>(s.vertices.size()));
    s.vertices.push_back(to_display(p));
  }
  s.polygons.push_back(std::move(ids));
}

}  // namespace

meshing::PolygonSoup dump_fronts(const std::vector<Piece>& pieces, const Box3& box, double time) {
  meshing::PolygonSoup s;
  PlaneTable table;
  const ConvexPolyhedron box_poly = make_box_polyhedron(box, table);
  const FT t(time);
  s.cell_arrays.reserve(2);  // references below stay valid
  auto& owner = s.add_cell_array("owner");
  auto& piece = s.add_cell_array("piece");
  for (std::size_t pi = 0; pi < pieces.size(); ++pi) {
    const Piece& p = pieces[pi];
    if (p.section < 0 || p.tau_grad == CGAL::NULL_VECTOR) continue;
    std::optional<ConvexPolyhedron> omega = box_poly;
    for (const auto& b : p.bounds) {
      ClipResult r = clip(*omega, table.intern(b), table);
      omega = std::move(r.inside);
      if (!omega) break;
    }
    if (!omega) continue;
    // {tau <= time}; the new face of the clipped part is the front, outward = larger tau.
    const OrientedPlane h = table.intern(
        K::Plane_3(p.tau_grad.x(), p.tau_grad.y(), p.tau_grad.z(), p.tau_const - t));
    const ClipResult r = clip(*omega, h, table);
    if (!r.split()) continue;
    for (const PolyFace& f : r.inside->faces) {
      if (f.plane.id != h.id) continue;
      std::vector<K::Point_3> loop;
      for (int v : f.loop) loop.push_back(r.inside->vertices[std::size_t(v)]);
      add_polygon(s, loop);
      owner.push_back(p.section);
      piece.push_back(static_cast<std::int32_t>(pi));
    }
  }
  s.add_point_array("arrival_time").assign(s.vertices.size(), time);
  return s;
}

meshing::PolygonSoup dump_cells(const Diagram& d, const std::vector<Piece>& pieces,
                                bool with_label) {
  meshing::PolygonSoup s;
  s.cell_arrays.reserve(4);  // references below stay valid
  auto& cell = s.add_cell_array("cell");
  auto& owner = s.add_cell_array("owner");
  auto& piece = s.add_cell_array("piece");
  std::vector<std::int32_t>* label = with_label ? &s.add_cell_array("label") : nullptr;
  for (std::size_t ci = 0; ci < d.cells.size(); ++ci) {
    const DiagramCell& c = d.cells[ci];
    const auto base = static_cast<std::int32_t>(s.vertices.size());
    for (const auto& v : c.poly.vertices) s.vertices.push_back(to_display(v));
    for (const PolyFace& f : c.poly.faces) {
      std::vector<std::int32_t> ids;
      for (int v : f.loop) ids.push_back(base + v);
      s.polygons.push_back(std::move(ids));
      cell.push_back(static_cast<std::int32_t>(ci));
      owner.push_back(pieces[std::size_t(c.owner)].section);
      piece.push_back(c.owner);
      if (label) label->push_back(c.label);
    }
  }
  return s;
}

meshing::PolygonSoup dump_regions(const std::vector<InterfaceRegion>& regions) {
  meshing::PolygonSoup s;
  s.cell_arrays.reserve(4);  // references below stay valid
  auto& region = s.add_cell_array("region");
  auto& front = s.add_cell_array("label_front");
  auto& back = s.add_cell_array("label_back");
  auto& owner = s.add_cell_array("owner");
  for (std::size_t i = 0; i < regions.size(); ++i) {
    add_polygon(s, regions[i].loop);
    region.push_back(static_cast<std::int32_t>(i));
    front.push_back(regions[i].front);
    back.push_back(regions[i].back);
    owner.push_back(regions[i].owner);
  }
  return s;
}

}  // namespace xsect::core::internal
