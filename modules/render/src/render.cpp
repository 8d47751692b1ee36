#include "xsect/render/render.h"

#include <vtkActor.h>
#include <vtkCamera.h>
#include <vtkCellArray.h>
#include <vtkCellData.h>
#include <vtkUnsignedCharArray.h>
#include <vtkLegendBoxActor.h>
#include <vtkLight.h>
#include <vtkNew.h>
#include <vtkPNGWriter.h>
#include <vtkPoints.h>
#include <vtkPolyData.h>
#include <vtkPolyDataMapper.h>
#include <vtkPolyDataNormals.h>
#include <vtkProperty.h>
#include <vtkRenderWindow.h>
#include <vtkRenderer.h>
#include <vtkTextActor.h>
#include <vtkTextProperty.h>
#include <vtkWindowToImageFilter.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <limits>

#include "xsect/common/errors.h"

namespace xsect::render {

View parse_view(const std::string& name) {
  if (name == "iso") return View::iso;
  if (name == "axial") return View::axial;
  if (name == "sagittal") return View::sagittal;
  if (name == "coronal") return View::coronal;
  throw InputError("", std::nullopt, "--view", "unknown view '" + name + "'",
                   "use iso, axial, sagittal or coronal");
}

namespace {

vtkNew<vtkPolyData> to_polydata(const meshing::LabelSurface& s) {
  vtkNew<vtkPolyData> pd;
  vtkNew<vtkPoints> pts;
  pts->SetDataTypeToDouble();
  pts->SetNumberOfPoints(static_cast<vtkIdType>(s.vertices.size()));
  for (std::size_t i = 0; i < s.vertices.size(); ++i)
    pts->SetPoint(static_cast<vtkIdType>(i), s.vertices[i].x, s.vertices[i].y, s.vertices[i].z);
  vtkNew<vtkCellArray> tris;
  for (const auto& t : s.triangles) {
    const vtkIdType ids[3] = {t[0], t[1], t[2]};
    tris->InsertNextCell(3, ids);
  }
  pd->SetPoints(pts);
  pd->SetPolys(tris);
  return pd;
}

struct Bounds {
  double lo[3] = {std::numeric_limits<double>::max(), std::numeric_limits<double>::max(),
                  std::numeric_limits<double>::max()};
  double hi[3] = {std::numeric_limits<double>::lowest(), std::numeric_limits<double>::lowest(),
                  std::numeric_limits<double>::lowest()};
  void add(const Point3& p) {
    const double c[3] = {p.x, p.y, p.z};
    for (int i = 0; i < 3; ++i) {
      lo[i] = std::min(lo[i], c[i]);
      hi[i] = std::max(hi[i], c[i]);
    }
  }
  bool empty() const { return lo[0] > hi[0]; }
};

/// Region and known-region boundaries of every section, as world polylines.
vtkNew<vtkPolyData> section_outlines(const sections::SectionSet& s, bool known, Bounds& b) {
  vtkNew<vtkPolyData> pd;
  vtkNew<vtkPoints> pts;
  vtkNew<vtkCellArray> lines;
  vtkNew<vtkUnsignedCharArray> colors;
  colors->SetNumberOfComponents(3);
  colors->SetName("colors");
  auto add_ring = [&](const sections::Section& sec, const Ring2& r, std::array<double, 3> c) {
    if (r.size() < 2) return;
    std::vector<vtkIdType> ids;
    for (const auto& p : r) {
      const Point3 w = sec.to_world(p);
      b.add(w);
      ids.push_back(pts->InsertNextPoint(w.x, w.y, w.z));
    }
    ids.push_back(ids.front());
    lines->InsertNextCell(static_cast<vtkIdType>(ids.size()), ids.data());
    const unsigned char rgb[3] = {static_cast<unsigned char>(255 * std::clamp(c[0], 0.0, 1.0)),
                                  static_cast<unsigned char>(255 * std::clamp(c[1], 0.0, 1.0)),
                                  static_cast<unsigned char>(255 * std::clamp(c[2], 0.0, 1.0))};
    colors->InsertNextTypedTuple(rgb);
  };
  for (const auto& sec : s.sections) {
    if (known) {
      if (!sec.known) continue;
      for (const auto& k : *sec.known) {
        add_ring(sec, k.outer, {0.85, 0.85, 0.85});
        for (const auto& h : k.holes) add_ring(sec, h, {0.85, 0.85, 0.85});
      }
    } else {
      for (const auto& r : sec.regions) {
        const auto* li = s.find_label(r.label);
        const std::array<double, 3> c = li ? li->color : std::array<double, 3>{1, 1, 1};
        // Darker than the surface so the contour stands out on it.
        const std::array<double, 3> d{0.6 * c[0], 0.6 * c[1], 0.6 * c[2]};
        add_ring(sec, r.shape.outer, d);
        for (const auto& h : r.shape.holes) add_ring(sec, h, d);
      }
    }
  }
  pd->SetPoints(pts);
  pd->SetLines(lines);
  pd->GetCellData()->SetScalars(colors);
  return pd;
}

}  // namespace

void render_png(const std::vector<SceneSurface>& surfaces, const sections::SectionSet* sections,
                const RenderOptions& opt, const std::string& png_path) {
  Bounds b;
  for (const auto& s : surfaces)
    for (const auto& v : s.surface.vertices) b.add(v);
  vtkNew<vtkRenderer> ren;
  ren->SetBackground(1.0, 1.0, 1.0);
  ren->SetBackground2(0.82, 0.86, 0.92);
  ren->GradientBackgroundOn();
  vtkNew<vtkLegendBoxActor> legend;
  int nlegend = 0;
  // A filled square as the legend symbol (a null symbol makes VTK warn once per entry).
  vtkNew<vtkPolyData> square;
  {
    vtkNew<vtkPoints> sp;
    for (const auto& xy : {std::array<double, 2>{0, 0}, {1, 0}, {1, 1}, {0, 1}}) sp->InsertNextPoint(xy[0], xy[1], 0);
    vtkNew<vtkCellArray> sq;
    const vtkIdType ids[4] = {0, 1, 2, 3};
    sq->InsertNextCell(4, ids);
    square->SetPoints(sp);
    square->SetPolys(sq);
  }
  legend->SetNumberOfEntries(static_cast<int>(surfaces.size()));
  for (const auto& s : surfaces) {
    if (s.surface.triangles.empty()) continue;
    auto pd = to_polydata(s.surface);
    vtkNew<vtkPolyDataNormals> normals;  // smooth shading of the flat facets
    normals->SetInputData(pd);
    normals->SetFeatureAngle(35.0);
    normals->ConsistencyOff();
    normals->AutoOrientNormalsOff();
    vtkNew<vtkPolyDataMapper> mapper;
    mapper->SetInputConnection(normals->GetOutputPort());
    vtkNew<vtkActor> actor;
    actor->SetMapper(mapper);
    actor->GetProperty()->SetColor(s.color[0], s.color[1], s.color[2]);
    actor->GetProperty()->SetOpacity(opt.opacity);
    actor->GetProperty()->SetSpecular(0.25);
    actor->GetProperty()->SetSpecularPower(20);
    ren->AddActor(actor);
    double c[3] = {s.color[0], s.color[1], s.color[2]};
    legend->SetEntry(nlegend++, square.Get(), s.name.c_str(), c);
  }
  if (sections) {
    for (bool known : {false, true}) {
      auto pd = section_outlines(*sections, known, b);
      if (pd->GetNumberOfCells() == 0) continue;
      vtkNew<vtkPolyDataMapper> mapper;
      mapper->SetInputData(pd);
      mapper->SetScalarModeToUseCellData();
      vtkNew<vtkActor> actor;
      actor->SetMapper(mapper);
      actor->GetProperty()->SetLineWidth(known ? 1.5f : 2.5f);
      actor->GetProperty()->LightingOff();
      ren->AddActor(actor);
    }
  }
  if (b.empty())
    throw InputError(png_path, std::nullopt, "", "nothing to render (no surfaces, no sections)");
  if (opt.legend && nlegend > 0) {
    legend->SetNumberOfEntries(nlegend);
    legend->GetPositionCoordinate()->SetCoordinateSystemToNormalizedViewport();
    legend->GetPositionCoordinate()->SetValue(0.82, 0.02);
    legend->GetPosition2Coordinate()->SetValue(0.17, std::min(0.96, 0.035 * nlegend + 0.02));
    legend->UseBackgroundOn();
    legend->SetBackgroundColor(1, 1, 1);
    legend->SetBackgroundOpacity(0.8);
    ren->AddActor2D(legend);
  }
  if (!opt.title.empty()) {
    vtkNew<vtkTextActor> title;
    title->SetInput(opt.title.c_str());
    title->GetTextProperty()->SetFontSize(22);
    title->GetTextProperty()->SetColor(0.1, 0.1, 0.1);
    title->SetDisplayPosition(12, opt.height - 36);
    ren->AddActor2D(title);
  }

  // Camera in LPS: x = patient left, y = posterior, z = superior (radiological views).
  const double c[3] = {0.5 * (b.lo[0] + b.hi[0]), 0.5 * (b.lo[1] + b.hi[1]),
                       0.5 * (b.lo[2] + b.hi[2])};
  double dir[3] = {0, 0, 0}, up[3] = {0, 0, 1};
  switch (opt.view) {
    case View::axial: dir[2] = -1; up[1] = -1; up[2] = 0; break;   // from inferior, anterior up
    case View::coronal: dir[1] = -1; break;                         // from anterior
    case View::sagittal: dir[0] = 1; break;                         // from patient left
    case View::iso: dir[0] = -0.55; dir[1] = -0.7; dir[2] = 0.45; break;
  }
  vtkCamera* cam = ren->GetActiveCamera();
  cam->SetFocalPoint(c);
  cam->SetPosition(c[0] + dir[0], c[1] + dir[1], c[2] + dir[2]);
  cam->SetViewUp(up);
  ren->ResetCamera(b.lo[0], b.hi[0], b.lo[1], b.hi[1], b.lo[2], b.hi[2]);
  cam->Zoom(1.15);
  ren->ResetCameraClippingRange();

  vtkNew<vtkRenderWindow> win;
  win->SetOffScreenRendering(1);
  win->SetSize(opt.width, opt.height);
  win->SetMultiSamples(8);
  win->AddRenderer(ren);
  win->Render();
  vtkNew<vtkWindowToImageFilter> grab;
  grab->SetInput(win);
  grab->SetInputBufferTypeToRGB();
  grab->ReadFrontBufferOff();
  grab->Update();
  vtkNew<vtkPNGWriter> writer;
  writer->SetFileName(png_path.c_str());
  writer->SetInputConnection(grab->GetOutputPort());
  writer->Write();
  std::error_code ec;
  if (writer->GetErrorCode() != 0 || !std::filesystem::exists(png_path, ec) ||
      std::filesystem::file_size(png_path, ec) == 0)
    throw InputError(png_path, std::nullopt, "", "could not write the PNG file",
                     "check that the folder exists and is writable");
}

}  // namespace xsect::render
