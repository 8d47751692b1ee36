#pragma once
// Hand-built labelled interface meshes for the io, meshing and eval tests (header only).
// Every mesh is conforming and exactly representable in doubles (small integer coordinates).
#include <map>
#include <tuple>

#include "xsect/meshing/interface_mesh.h"

namespace xsect::testmesh {

using meshing::InterfaceMesh;
using meshing::Label;

/// Builds an InterfaceMesh from quads and triangles, sharing vertices with equal coordinates.
class Builder {
 public:
  std::int32_t vertex(const Point3& p) {
    const auto key = std::make_tuple(p.x, p.y, p.z);
    auto it = ids_.find(key);
    if (it != ids_.end()) return it->second;
    const auto i = static_cast<std::int32_t>(m.vertices.size());
    m.vertices.push_back(p);
    ids_.emplace(key, i);
    return i;
  }
  /// Triangle whose normal (b-a)x(c-a) points from `back` into `front`.
  void tri(const Point3& a, const Point3& b, const Point3& c, Label back, Label front,
           std::int32_t owner = 0) {
    m.triangles.push_back({vertex(a), vertex(b), vertex(c)});
    m.label_back.push_back(back);
    m.label_front.push_back(front);
    m.owner.push_back(owner);
  }
  /// Quad a, b, c, d counter-clockwise seen from the front side; split along a-c.
  void quad(const Point3& a, const Point3& b, const Point3& c, const Point3& d, Label back,
            Label front) {
    tri(a, b, c, back, front);
    tri(a, c, d, back, front);
  }
  /// The six faces of the box [lo, hi], normals out; `outside(face)` gives the label beyond
  /// face 0..5 = -x, +x, -y, +y, -z, +z. Faces with outside < 0 are skipped.
  template <class Outside>
  void box(const Point3& lo, const Point3& hi, Label inside, Outside outside) {
    const double x0 = lo.x, y0 = lo.y, z0 = lo.z, x1 = hi.x, y1 = hi.y, z1 = hi.z;
    const Label o[6] = {outside(0), outside(1), outside(2), outside(3), outside(4), outside(5)};
    if (o[0] >= 0) quad({x0, y0, z0}, {x0, y0, z1}, {x0, y1, z1}, {x0, y1, z0}, inside, o[0]);
    if (o[1] >= 0) quad({x1, y0, z0}, {x1, y1, z0}, {x1, y1, z1}, {x1, y0, z1}, inside, o[1]);
    if (o[2] >= 0) quad({x0, y0, z0}, {x1, y0, z0}, {x1, y0, z1}, {x0, y0, z1}, inside, o[2]);
    if (o[3] >= 0) quad({x0, y1, z0}, {x0, y1, z1}, {x1, y1, z1}, {x1, y1, z0}, inside, o[3]);
    if (o[4] >= 0) quad({x0, y0, z0}, {x0, y1, z0}, {x1, y1, z0}, {x1, y0, z0}, inside, o[4]);
    if (o[5] >= 0) quad({x0, y0, z1}, {x1, y0, z1}, {x1, y1, z1}, {x0, y1, z1}, inside, o[5]);
  }
  void box(const Point3& lo, const Point3& hi, Label inside, Label outside) {
    box(lo, hi, inside, [outside](int) { return outside; });
  }

  InterfaceMesh m;

 private:
  std::map<std::tuple<double, double, double>, std::int32_t> ids_;
};

/// Unit cube [0,1]^3 of label 1 in label 0.
inline InterfaceMesh unit_cube(Label l = 1) {
  Builder b;
  b.box({0, 0, 0}, {1, 1, 1}, l, 0);
  return b.m;
}

/// Cubes [0,1]^3 (label 1) and [1,2]x[0,1]^2 (label 2) sharing the face x = 1 (one
/// interface 1|2), label 0 outside. 12 vertices, 22 triangles.
inline InterfaceMesh two_cubes_sharing_a_face() {
  Builder b;
  b.box({0, 0, 0}, {1, 1, 1}, 1, [](int f) { return f == 1 ? 2 : 0; });
  b.box({1, 0, 0}, {2, 1, 1}, 2, [](int f) { return f == 0 ? -1 : 0; });
  return b.m;
}

/// Cube [0,3]^3 of label 1 with a cavity [1,2]^3 filled by label 2. Label 1 has two
/// components (outer shell volume 27, cavity wall volume -1), label 2 volume 1.
inline InterfaceMesh cube_with_cavity() {
  Builder b;
  b.box({0, 0, 0}, {3, 3, 3}, 1, 0);
  b.box({1, 1, 1}, {2, 2, 2}, 2, 1);
  return b.m;
}

}  // namespace xsect::testmesh
