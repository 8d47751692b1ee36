// xsect::io VTK XML PolyData (.vtp): the interface mesh and per-label surfaces.
// The only VTK translation unit of the project's I/O.
#include <vtkCellArray.h>
#include <vtkCellData.h>
#include <vtkCommand.h>
#include <vtkDataArray.h>
#include <vtkDoubleArray.h>
#include <vtkFieldData.h>
#include <vtkIntArray.h>
#include <vtkNew.h>
#include <vtkPointData.h>
#include <vtkPoints.h>
#include <vtkPolyData.h>
#include <vtkSmartPointer.h>
#include <vtkXMLPolyDataReader.h>
#include <vtkXMLPolyDataWriter.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>

#include "mesh_formats.h"
#include "xsect/io/mesh_io.h"

namespace xsect::io {

using namespace detail;
using meshing::InterfaceMesh;

namespace {

/// Collects VTK error events of one object instead of letting VTK print them.
class ErrorCatcher : public vtkCommand {
 public:
  static ErrorCatcher* New() { return new ErrorCatcher; }
  void Execute(vtkObject*, unsigned long, void* data) override {
    if (message.empty() && data) message = static_cast<const char*>(data);
    if (message.empty()) message = "VTK error";
  }
  std::string message;
};

vtkSmartPointer<vtkPoints> make_points(const std::vector<Point3>& v) {
  auto pts = vtkSmartPointer<vtkPoints>::New();
  pts->SetDataTypeToDouble();
  pts->SetNumberOfPoints(static_cast<vtkIdType>(v.size()));
  for (std::size_t i = 0; i < v.size(); ++i)
    pts->SetPoint(static_cast<vtkIdType>(i), v[i].x, v[i].y, v[i].z);
  return pts;
}

vtkSmartPointer<vtkCellArray> make_triangles(const std::vector<meshing::Tri>& t) {
  auto cells = vtkSmartPointer<vtkCellArray>::New();
  cells->AllocateExact(static_cast<vtkIdType>(t.size()), static_cast<vtkIdType>(3 * t.size()));
  for (const auto& tri : t) {
    const vtkIdType ids[3] = {tri[0], tri[1], tri[2]};
    cells->InsertNextCell(3, ids);
  }
  return cells;
}

vtkSmartPointer<vtkIntArray> make_int_array(const char* name, const std::vector<std::int32_t>& v) {
  auto a = vtkSmartPointer<vtkIntArray>::New();
  a->SetName(name);
  a->SetNumberOfComponents(1);
  a->SetNumberOfTuples(static_cast<vtkIdType>(v.size()));
  for (std::size_t i = 0; i < v.size(); ++i) a->SetValue(static_cast<vtkIdType>(i), v[i]);
  return a;
}

void write_polydata(vtkPolyData* pd, const std::string& path) {
  vtkNew<vtkXMLPolyDataWriter> w;
  vtkNew<ErrorCatcher> err;
  w->AddObserver(vtkCommand::ErrorEvent, err);
  w->SetFileName(path.c_str());
  w->SetInputData(pd);
  w->SetDataModeToAppended();
  w->EncodeAppendedDataOff();  // raw binary appended block
  w->SetCompressorTypeToNone();
  w->SetHeaderTypeToUInt64();
  if (w->Write() != 1 || !err->message.empty())
    fail(path, "", "cannot write" + (err->message.empty() ? "" : ": " + err->message));
}

/// Reads a .vtp into a vtkPolyData whose cells are all polygons (polys only); throws
/// InputError naming `path` otherwise.
vtkSmartPointer<vtkPolyData> read_polygon_polydata(const std::string& path) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) fail(path, "", "no such file");
  {
    std::ifstream in(path, std::ios::binary);
    if (!in) fail(path, "", "cannot open for reading");
    std::string head(4096, '\0');
    in.read(&head[0], static_cast<std::streamsize>(head.size()));
    head.resize(static_cast<std::size_t>(in.gcount()));
    if (head.find("<VTKFile") == std::string::npos)
      fail(path, "", "not a VTK XML file", "expected a .vtp written by VTK");
    if (head.find("type=\"PolyData\"") == std::string::npos)
      fail(path, "", "not a VTK XML PolyData (.vtp) file");
  }
  vtkNew<vtkXMLPolyDataReader> r;
  vtkNew<ErrorCatcher> err;
  r->AddObserver(vtkCommand::ErrorEvent, err);
  r->SetFileName(path.c_str());
  r->Update();
  vtkSmartPointer<vtkPolyData> pd = r->GetOutput();
  if (!err->message.empty() || !pd)
    fail(path, "", "unreadable VTK PolyData" + (err->message.empty() ? "" : ": " + err->message));
  if (pd->GetNumberOfVerts() + pd->GetNumberOfLines() + pd->GetNumberOfStrips() > 0)
    fail(path, "cells", "contains vertex, line or strip cells", "only polygons are accepted");
  return pd;
}

/// Reads a .vtp into a vtkPolyData whose cells are all triangles (polys only); throws
/// InputError naming `path` otherwise.
vtkSmartPointer<vtkPolyData> read_triangle_polydata(const std::string& path) {
  vtkSmartPointer<vtkPolyData> pd = read_polygon_polydata(path);
  vtkCellArray* polys = pd->GetPolys();
  const vtkIdType n = polys ? polys->GetNumberOfCells() : 0;
  for (vtkIdType c = 0; c < n; ++c)
    if (polys->GetCellSize(c) != 3)
      fail(path, "polys[" + std::to_string(c) + "]",
           "non-triangle cell with " + std::to_string(polys->GetCellSize(c)) + " points",
           "only triangles are accepted");
  return pd;
}

void to_surface(vtkPolyData* pd, std::vector<Point3>& verts, std::vector<meshing::Tri>& tris,
                const std::string& path) {
  const vtkIdType np = pd->GetNumberOfPoints();
  if (np > std::numeric_limits<std::int32_t>::max()) fail(path, "points", "too many points");
  verts.resize(static_cast<std::size_t>(np));
  for (vtkIdType i = 0; i < np; ++i) {
    double p[3];
    pd->GetPoint(i, p);
    verts[static_cast<std::size_t>(i)] = {p[0], p[1], p[2]};
  }
  vtkCellArray* polys = pd->GetPolys();
  const vtkIdType n = polys ? polys->GetNumberOfCells() : 0;
  tris.resize(static_cast<std::size_t>(n));
  vtkNew<vtkIdList> ids;
  for (vtkIdType c = 0; c < n; ++c) {
    polys->GetCellAtId(c, ids);
    for (int k = 0; k < 3; ++k) {
      const vtkIdType v = ids->GetId(k);
      if (v < 0 || v >= np)
        fail(path, "polys[" + std::to_string(c) + "]", "point index out of range");
      tris[static_cast<std::size_t>(c)][k] = static_cast<std::int32_t>(v);
    }
  }
}

/// Reads integer cell array `name` (any integer-valued numeric type) of `n` tuples.
bool read_int_cell_array(vtkPolyData* pd, const char* name, vtkIdType n,
                         std::vector<std::int32_t>& out, const std::string& path) {
  vtkDataArray* a = pd->GetCellData()->GetArray(name);
  if (!a) return false;
  if (a->GetNumberOfComponents() != 1 || a->GetNumberOfTuples() != n)
    fail(path, name, "cell array must have one component per triangle");
  out.resize(static_cast<std::size_t>(n));
  for (vtkIdType i = 0; i < n; ++i) {
    const double v = a->GetTuple1(i);
    if (!(v == std::floor(v)) || v < std::numeric_limits<std::int32_t>::min() ||
        v > std::numeric_limits<std::int32_t>::max())
      fail(path, std::string(name) + "[" + std::to_string(i) + "]", "not a 32-bit integer");
    out[static_cast<std::size_t>(i)] = static_cast<std::int32_t>(v);
  }
  return true;
}

bool is_integer_type(vtkDataArray* a) {
  switch (a->GetDataType()) {
    case VTK_CHAR: case VTK_SIGNED_CHAR: case VTK_UNSIGNED_CHAR: case VTK_SHORT:
    case VTK_UNSIGNED_SHORT: case VTK_INT: case VTK_UNSIGNED_INT: case VTK_LONG:
    case VTK_UNSIGNED_LONG: case VTK_LONG_LONG: case VTK_UNSIGNED_LONG_LONG: case VTK_ID_TYPE:
      return true;
    default:
      return false;
  }
}

}  // namespace

void write_interface_vtp(const InterfaceMesh& m, const std::string& path) {
  XSECT_CHECK(m.label_front.size() == m.triangles.size(), "label_front size");
  XSECT_CHECK(m.label_back.size() == m.triangles.size(), "label_back size");
  XSECT_CHECK(m.owner.empty() || m.owner.size() == m.triangles.size(), "owner size");
  vtkNew<vtkPolyData> pd;
  pd->SetPoints(make_points(m.vertices));
  pd->SetPolys(make_triangles(m.triangles));
  pd->GetCellData()->AddArray(make_int_array("label_front", m.label_front));
  pd->GetCellData()->AddArray(make_int_array("label_back", m.label_back));
  if (!m.owner.empty()) pd->GetCellData()->AddArray(make_int_array("owner", m.owner));
  write_polydata(pd, path);
}

InterfaceMesh read_interface_vtp(const std::string& path) {
  vtkSmartPointer<vtkPolyData> pd = read_triangle_polydata(path);
  InterfaceMesh m;
  to_surface(pd, m.vertices, m.triangles, path);
  const auto n = static_cast<vtkIdType>(m.triangles.size());
  if (!read_int_cell_array(pd, "label_front", n, m.label_front, path))
    fail(path, "label_front", "missing cell array", "is this an xsect interfaces.vtp?");
  if (!read_int_cell_array(pd, "label_back", n, m.label_back, path))
    fail(path, "label_back", "missing cell array", "is this an xsect interfaces.vtp?");
  read_int_cell_array(pd, "owner", n, m.owner, path);
  meshing::LabelSurface check;
  check.vertices = m.vertices;
  check_surface(check, path);
  return m;
}

void write_polygon_soup_vtp(const meshing::PolygonSoup& s, const std::string& path) {
  vtkNew<vtkPolyData> pd;
  pd->SetPoints(make_points(s.vertices));
  auto cells = vtkSmartPointer<vtkCellArray>::New();
  std::vector<vtkIdType> ids;
  for (const auto& poly : s.polygons) {
    XSECT_CHECK(poly.size() >= 3, "polygon with fewer than 3 vertices");
    ids.assign(poly.begin(), poly.end());
    cells->InsertNextCell(static_cast<vtkIdType>(ids.size()), ids.data());
  }
  pd->SetPolys(cells);
  for (const auto& [name, values] : s.cell_arrays) {
    XSECT_CHECK(values.size() == s.polygons.size(), "cell array size");
    pd->GetCellData()->AddArray(make_int_array(name.c_str(), values));
  }
  for (const auto& [name, values] : s.point_arrays) {
    XSECT_CHECK(values.size() == s.vertices.size(), "point array size");
    vtkNew<vtkDoubleArray> a;
    a->SetName(name.c_str());
    a->SetNumberOfTuples(static_cast<vtkIdType>(values.size()));
    for (std::size_t i = 0; i < values.size(); ++i) a->SetValue(static_cast<vtkIdType>(i), values[i]);
    pd->GetPointData()->AddArray(a);
  }
  write_polydata(pd, path);
}

meshing::PolygonSoup read_polygon_soup_vtp(const std::string& path) {
  vtkSmartPointer<vtkPolyData> pd = read_polygon_polydata(path);
  meshing::PolygonSoup s;
  const vtkIdType np = pd->GetNumberOfPoints();
  if (np > std::numeric_limits<std::int32_t>::max()) fail(path, "points", "too many points");
  s.vertices.resize(static_cast<std::size_t>(np));
  for (vtkIdType i = 0; i < np; ++i) {
    double p[3];
    pd->GetPoint(i, p);
    if (!std::isfinite(p[0]) || !std::isfinite(p[1]) || !std::isfinite(p[2]))
      fail(path, "points[" + std::to_string(i) + "]", "non-finite coordinate");
    s.vertices[static_cast<std::size_t>(i)] = {p[0], p[1], p[2]};
  }
  vtkCellArray* polys = pd->GetPolys();
  const vtkIdType n = polys ? polys->GetNumberOfCells() : 0;
  s.polygons.resize(static_cast<std::size_t>(n));
  vtkNew<vtkIdList> ids;
  for (vtkIdType c = 0; c < n; ++c) {
    polys->GetCellAtId(c, ids);
    if (ids->GetNumberOfIds() < 3)
      fail(path, "polys[" + std::to_string(c) + "]", "polygon with fewer than 3 points");
    for (vtkIdType k = 0; k < ids->GetNumberOfIds(); ++k) {
      const vtkIdType v = ids->GetId(k);
      if (v < 0 || v >= np)
        fail(path, "polys[" + std::to_string(c) + "]", "point index out of range");
      s.polygons[static_cast<std::size_t>(c)].push_back(static_cast<std::int32_t>(v));
    }
  }
  vtkCellData* cd = pd->GetCellData();
  for (int i = 0; i < cd->GetNumberOfArrays(); ++i) {
    vtkDataArray* a = cd->GetArray(i);
    if (!a || !a->GetName() || a->GetNumberOfComponents() != 1 || !is_integer_type(a)) continue;
    std::vector<std::int32_t> v;
    if (read_int_cell_array(pd, a->GetName(), n, v, path)) s.cell_arrays.emplace_back(a->GetName(), std::move(v));
  }
  vtkPointData* ptd = pd->GetPointData();
  for (int i = 0; i < ptd->GetNumberOfArrays(); ++i) {
    vtkDataArray* a = ptd->GetArray(i);
    if (!a || !a->GetName() || a->GetNumberOfComponents() != 1) continue;
    if (a->GetNumberOfTuples() != np) fail(path, a->GetName(), "point array must have one value per point");
    std::vector<double> v(static_cast<std::size_t>(np));
    for (vtkIdType k = 0; k < np; ++k) v[static_cast<std::size_t>(k)] = a->GetTuple1(k);
    s.point_arrays.emplace_back(a->GetName(), std::move(v));
  }
  return s;
}

void detail::write_surface_vtp(const LabelSurface& s, const std::string& path,
                               const std::array<double, 3>& rgb) {
  vtkNew<vtkPolyData> pd;
  pd->SetPoints(make_points(s.vertices));
  pd->SetPolys(make_triangles(s.triangles));
  pd->GetCellData()->AddArray(
      make_int_array("label", std::vector<std::int32_t>(s.triangles.size(), s.label)));
  vtkNew<vtkDoubleArray> color;
  color->SetName("color");
  color->SetNumberOfComponents(3);
  color->InsertNextTuple3(rgb[0], rgb[1], rgb[2]);
  pd->GetFieldData()->AddArray(color);
  write_polydata(pd, path);
}

LabelSurface detail::read_surface_vtp(const std::string& path) {
  vtkSmartPointer<vtkPolyData> pd = read_triangle_polydata(path);
  LabelSurface s;
  to_surface(pd, s.vertices, s.triangles, path);
  std::vector<std::int32_t> labels;
  if (read_int_cell_array(pd, "label", static_cast<vtkIdType>(s.triangles.size()), labels, path) &&
      !labels.empty()) {
    for (std::size_t i = 1; i < labels.size(); ++i)
      if (labels[i] != labels[0])
        fail(path, "label[" + std::to_string(i) + "]",
             "a label surface file holds one label, found " + std::to_string(labels[0]) +
                 " and " + std::to_string(labels[i]));
    s.label = labels[0];
  }
  check_surface(s, path);
  return s;
}

}  // namespace xsect::io
