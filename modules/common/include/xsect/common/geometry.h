#pragma once
/// xsect::common geometry: the plain double types that cross module boundaries.
/// Exact (CGAL Epeck) types never appear in public headers; each module converts once,
/// privately (DESIGN.md §3 "Exactness rules").
#include <array>
#include <cmath>
#include <vector>

namespace xsect {

struct Point2 {
  double x = 0, y = 0;  ///< in-plane (u, v) coordinates, mm
  friend bool operator==(const Point2& a, const Point2& b) { return a.x == b.x && a.y == b.y; }
  friend bool operator!=(const Point2& a, const Point2& b) { return !(a == b); }
};

struct Point3 {
  double x = 0, y = 0, z = 0;  ///< world coordinates, LPS mm
  friend bool operator==(const Point3& a, const Point3& b) {
    return a.x == b.x && a.y == b.y && a.z == b.z;
  }
  friend bool operator!=(const Point3& a, const Point3& b) { return !(a == b); }
};
using Vector3 = Point3;

inline Point3 operator+(const Point3& a, const Point3& b) { return {a.x + b.x, a.y + b.y, a.z + b.z}; }
inline Point3 operator-(const Point3& a, const Point3& b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
inline Point3 operator*(double s, const Point3& a) { return {s * a.x, s * a.y, s * a.z}; }
inline double dot(const Point3& a, const Point3& b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
inline Point3 cross(const Point3& a, const Point3& b) {
  return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}
inline double norm(const Point3& a) { return std::sqrt(dot(a, a)); }

/// A closed ring of vertices, the closing edge implicit (last vertex != first).
using Ring2 = std::vector<Point2>;

/// A polygon with holes. Convention after validation: outer counter-clockwise, holes
/// clockwise, all rings simple, holes strictly inside the outer ring and disjoint.
struct Polygon2WithHoles {
  Ring2 outer;
  std::vector<Ring2> holes;
};

/// Axis-aligned box in world mm.
struct Box3 {
  Point3 min, max;
};

/// Signed area of a ring (positive = counter-clockwise). Double precision: for reports
/// and orientation of well-separated input only; exact predicates live in the modules.
inline double signed_area(const Ring2& r) {
  double a = 0;
  for (std::size_t i = 0, n = r.size(); i < n; ++i) {
    const Point2& p = r[i];
    const Point2& q = r[(i + 1) % n];
    a += p.x * q.y - q.x * p.y;
  }
  return 0.5 * a;
}

}  // namespace xsect
