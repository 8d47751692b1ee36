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
#include <vtkSmartPointer.h>
#include <vtkTextActor.h>
#include <vtkTextProperty.h>
#include <vtkWindowToImageFilter.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <limits>
#include <map>
#include <set>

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

namespace {

vtkSmartPointer<vtkRenderer> make_renderer() {
  auto ren = vtkSmartPointer<vtkRenderer>::New();
  ren->SetBackground(1.0, 1.0, 1.0);
  ren->SetBackground2(0.82, 0.86, 0.92);
  ren->GradientBackgroundOn();
  return ren;
}

struct LegendEntry {
  std::string name;
  std::array<double, 3> color;
};

/// Legend box at the lower right, a filled square per entry.
void add_legend(vtkRenderer* ren, const std::vector<LegendEntry>& entries) {
  if (entries.empty()) return;
  // A filled square as the legend symbol (a null symbol makes VTK warn once per entry).
  vtkNew<vtkPolyData> square;
  vtkNew<vtkPoints> sp;
  for (const auto& xy : {std::array<double, 2>{0, 0}, {1, 0}, {1, 1}, {0, 1}}) sp->InsertNextPoint(xy[0], xy[1], 0);
  vtkNew<vtkCellArray> sq;
  const vtkIdType ids[4] = {0, 1, 2, 3};
  sq->InsertNextCell(4, ids);
  square->SetPoints(sp);
  square->SetPolys(sq);
  vtkNew<vtkLegendBoxActor> legend;
  const int n = static_cast<int>(entries.size());
  legend->SetNumberOfEntries(n);
  // vtkLegendBoxActor shrinks the text of every entry until the longest fits the box: mesh
  // file stems of 40+ characters (the ultrasound models) made all names unreadably small.
  // Long names keep their start and end; the box widens with the longest.
  constexpr std::size_t kMaxChars = 34;
  std::size_t longest = 0;
  for (int i = 0; i < n; ++i) {
    std::string name = entries[i].name;
    if (name.size() > kMaxChars) name = name.substr(0, 8) + "..." + name.substr(name.size() - (kMaxChars - 11));
    longest = std::max(longest, name.size());
    double c[3] = {entries[i].color[0], entries[i].color[1], entries[i].color[2]};
    legend->SetEntry(i, square.Get(), name.c_str(), c);
  }
  const double width = std::clamp(0.008 * double(longest) + 0.03, 0.17, 0.3);
  legend->GetPositionCoordinate()->SetCoordinateSystemToNormalizedViewport();
  legend->GetPositionCoordinate()->SetValue(0.99 - width, 0.02);
  legend->GetPosition2Coordinate()->SetValue(width, std::min(0.96, 0.035 * n + 0.02));
  legend->UseBackgroundOn();
  legend->SetBackgroundColor(1, 1, 1);
  legend->SetBackgroundOpacity(0.8);
  ren->AddActor2D(legend);
}

/// Title, camera on `b` for `opt.view`, offscreen window, PNG.
void shoot(vtkRenderer* ren, const Bounds& b, const RenderOptions& opt, const std::string& png_path) {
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
  // vtkPNGWriter logs its failures in colour on stderr; the error below names the file.
  const int warnings = vtkObject::GetGlobalWarningDisplay();
  vtkObject::GlobalWarningDisplayOff();
  writer->Write();
  vtkObject::SetGlobalWarningDisplay(warnings);
  std::error_code ec;
  if (writer->GetErrorCode() != 0 || !std::filesystem::exists(png_path, ec) ||
      std::filesystem::file_size(png_path, ec) == 0)
    throw InputError(png_path, std::nullopt, "", "could not write the PNG file",
                     "check that the folder exists and is writable");
}

/// Region boundaries (label colours, darker) and known-region boundaries (grey) as lines.
void add_section_outlines(vtkRenderer* ren, const sections::SectionSet& s, Bounds& b) {
  for (bool known : {false, true}) {
    auto pd = section_outlines(s, known, b);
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

unsigned char to_byte(double c) { return static_cast<unsigned char>(std::lround(255 * std::clamp(c, 0.0, 1.0))); }

}  // namespace

void render_png(const std::vector<SceneSurface>& surfaces, const sections::SectionSet* sections,
                const RenderOptions& opt, const std::string& png_path) {
  Bounds b;
  for (const auto& s : surfaces)
    for (const auto& v : s.surface.vertices) b.add(v);
  vtkSmartPointer<vtkRenderer> ren = make_renderer();
  std::vector<LegendEntry> legend;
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
    legend.push_back({s.name, s.color});
  }
  if (sections) add_section_outlines(ren, *sections, b);
  if (b.empty())
    throw InputError(png_path, std::nullopt, "", "nothing to render (no surfaces, no sections)");
  if (opt.legend) add_legend(ren, legend);
  shoot(ren, b, opt, png_path);
}

std::array<double, 3> category_color(std::int64_t i) {
  // Hue by the golden ratio, two alternating saturation/value levels: neighbours differ.
  const double h = std::fmod(0.12 + 0.618033988749895 * static_cast<double>(i < 0 ? -7 * i + 3 : i), 1.0);
  const double sat = (i & 1) ? 0.55 : 0.75, val = (i & 2) ? 0.80 : 0.95;
  const double h6 = 6 * (h < 0 ? h + 1 : h);
  const int k = static_cast<int>(h6) % 6;
  const double f = h6 - std::floor(h6), p = val * (1 - sat), q = val * (1 - sat * f),
               t = val * (1 - sat * (1 - f));
  switch (k) {
    case 0: return {val, t, p};
    case 1: return {q, val, p};
    case 2: return {p, val, t};
    case 3: return {p, q, val};
    case 4: return {t, p, val};
    default: return {val, p, q};
  }
}

void render_stage_png(const meshing::PolygonSoup& soup, const StageStyle& style,
                      const sections::SectionSet* sections, const RenderOptions& opt,
                      const std::string& png_path) {
  const std::vector<std::int32_t>* value = soup.cell_array(style.color_by);
  if (!value)
    throw InputError(png_path, std::nullopt, style.color_by, "the stage file has no such cell array",
                     "see docs/output.md for the arrays of each stage file");
  XSECT_CHECK(value->size() == soup.polygons.size(), "colour array size");
  const std::vector<std::int32_t>* cell = soup.cell_array("cell");
  // Group polygons into cells (consecutive polygons with one "cell" value; else one each).
  std::vector<std::size_t> starts;
  for (std::size_t i = 0; i < soup.polygons.size(); ++i)
    if (!cell || i == 0 || (*cell)[i] != (*cell)[i - 1]) starts.push_back(i);
  starts.push_back(soup.polygons.size());
  std::map<std::int32_t, const StageStyle::Entry*> table;
  for (const auto& e : style.colors) table[e.value] = &e;

  vtkNew<vtkPoints> pts;
  pts->SetDataTypeToDouble();
  vtkNew<vtkCellArray> polys;
  vtkNew<vtkUnsignedCharArray> rgb;
  rgb->SetNumberOfComponents(3);
  rgb->SetName("colors");
  Bounds b;
  std::set<std::int32_t> drawn;
  std::vector<vtkIdType> ids;
  for (std::size_t g = 0; g + 1 < starts.size(); ++g) {
    // Vertex centroid of the cell (each vertex index once).
    std::set<std::int32_t> verts;
    for (std::size_t i = starts[g]; i < starts[g + 1]; ++i)
      verts.insert(soup.polygons[i].begin(), soup.polygons[i].end());
    Point3 c{0, 0, 0};
    for (std::int32_t v : verts) c = c + soup.vertices[std::size_t(v)];
    c = (1.0 / static_cast<double>(verts.size())) * c;
    if (std::find(style.hidden.begin(), style.hidden.end(), (*value)[starts[g]]) != style.hidden.end())
      continue;
    if (style.clip_axis >= 0) {
      const double x = style.clip_axis == 0 ? c.x : style.clip_axis == 1 ? c.y : c.z;
      if (style.clip_keep_above ? !(x > style.clip_value) : !(x < style.clip_value)) continue;
    }
    std::map<std::int32_t, vtkIdType> point_of;
    for (std::int32_t v : verts) {
      const Point3 p = c + style.shrink * (soup.vertices[std::size_t(v)] - c);
      b.add(p);
      point_of[v] = pts->InsertNextPoint(p.x, p.y, p.z);
    }
    for (std::size_t i = starts[g]; i < starts[g + 1]; ++i) {
      ids.clear();
      for (std::int32_t v : soup.polygons[i]) ids.push_back(point_of[v]);
      polys->InsertNextCell(static_cast<vtkIdType>(ids.size()), ids.data());
      const auto it = table.find((*value)[i]);
      const std::array<double, 3> col = it != table.end() ? it->second->color
                                                          : std::array<double, 3>{0.6, 0.6, 0.6};
      const unsigned char px[3] = {to_byte(col[0]), to_byte(col[1]), to_byte(col[2])};
      rgb->InsertNextTypedTuple(px);
      drawn.insert((*value)[i]);
    }
  }
  if (b.empty())
    throw InputError(png_path, std::nullopt, "", "nothing to render",
                     style.clip_axis >= 0 || !style.hidden.empty() ? "--clip / --hide leave no cell to draw"
                                                                    : "the stage file is empty");
  vtkNew<vtkPolyData> pd;
  pd->SetPoints(pts);
  pd->SetPolys(polys);
  pd->GetCellData()->SetScalars(rgb);
  vtkNew<vtkPolyDataMapper> mapper;
  mapper->SetInputData(pd);
  mapper->SetScalarModeToUseCellData();
  mapper->SetColorModeToDirectScalars();
  vtkNew<vtkActor> actor;
  actor->SetMapper(mapper);
  actor->GetProperty()->SetInterpolationToFlat();
  actor->GetProperty()->SetOpacity(opt.opacity);
  if (style.edges) {
    actor->GetProperty()->EdgeVisibilityOn();
    actor->GetProperty()->SetEdgeColor(0.15, 0.15, 0.15);
    actor->GetProperty()->SetLineWidth(1.0f);
  }
  vtkSmartPointer<vtkRenderer> ren = make_renderer();
  ren->AddActor(actor);
  if (sections) add_section_outlines(ren, *sections, b);
  if (opt.legend) {
    constexpr std::size_t max_entries = 24;
    std::vector<LegendEntry> legend;
    for (std::int32_t v : drawn) {
      if (legend.size() + 1 == max_entries && drawn.size() > max_entries) {
        legend.push_back({"+" + std::to_string(drawn.size() - legend.size()) + " more", {0.6, 0.6, 0.6}});
        break;
      }
      const auto it = table.find(v);
      legend.push_back({it != table.end() && !it->second->name.empty() ? it->second->name
                                                                        : style.color_by + " " + std::to_string(v),
                        it != table.end() ? it->second->color : std::array<double, 3>{0.6, 0.6, 0.6}});
    }
    add_legend(ren, legend);
  }
  shoot(ren, b, opt, png_path);
}

}  // namespace xsect::render

extern "C" const xsect::render::Api* xsect_render_api_v1() {
  static const xsect::render::Api api{&xsect::render::parse_view, &xsect::render::render_png,
                                      &xsect::render::render_stage_png, &xsect::render::category_color};
  return &api;
}
