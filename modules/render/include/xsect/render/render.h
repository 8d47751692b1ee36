#pragma once
/// xsect::render — offscreen VTK pictures of labelled surfaces, optionally with the input
/// sections drawn as outlines. VTK 9.1 on Debian renders through X11 only: without a
/// display the caller must run under `xvfb-run -a` (the `xsect render` command re-runs
/// itself that way when DISPLAY is unset).
/// The module is a shared library, libxsect_render.so, that the xsect CLI loads at run
/// time (dlopen) through `xsect_render_api_v1()` below, only for `xsect render`: linked into
/// the executable, VTK's rendering stack (OpenGL, X11, FreeType, MPI: ~50 shared libraries)
/// cost every xsect command ~60 ms CPU of start-up (docs/core-performance.md). Programs may
/// also link it and call the functions directly (the tests do).
#include <array>
#include <string>
#include <vector>

#include "xsect/meshing/interface_mesh.h"
#include "xsect/meshing/polygon_soup.h"
#include "xsect/sections/section_set.h"

namespace xsect::render {

/// Camera presets in LPS world coordinates, radiological convention (patient left on the
/// picture's right): axial looks from inferior to superior with anterior up; coronal looks
/// from anterior with superior up; sagittal looks from the patient's left with superior up;
/// iso is a 3/4 view from anterior, patient right and superior, with superior up.
enum class View { iso, axial, sagittal, coronal };

/// "iso" -> View::iso ...; throws xsect::InputError on an unknown name.
View parse_view(const std::string& name);

struct RenderOptions {
  View view = View::iso;
  int width = 1200, height = 900;  ///< pixels
  double opacity = 1.0;            ///< surface opacity in (0, 1]
  bool legend = true;              ///< label names and colours
  std::string title;               ///< drawn top-left when not empty
};

struct SceneSurface {
  meshing::LabelSurface surface;
  std::array<double, 3> color{0.5, 0.5, 0.5};
  std::string name;
};

/// Renders `surfaces` (and, if `sections` is not null, every section's region boundaries in
/// their label colours and its known-region boundary in grey) to a PNG file.
/// Throws xsect::InputError if the PNG cannot be written or nothing is to be drawn.
void render_png(const std::vector<SceneSurface>& surfaces, const sections::SectionSet* sections,
                const RenderOptions& opt, const std::string& png_path);

/// Drawing a stage file (core::StageDump written by `xsect reconstruct --dump-stages`).
struct StageStyle {
  /// Integer cell array giving each polygon's colour (e.g. "label", "owner", "cell").
  std::string color_by;
  /// One colour and legend name per value; values not listed are drawn grey, unnamed.
  struct Entry {
    std::int32_t value = 0;
    std::array<double, 3> color{0.5, 0.5, 0.5};
    std::string name;
  };
  std::vector<Entry> colors;
  /// Every cell (the polygons sharing a value of the cell array "cell"; each polygon alone
  /// when there is none) is scaled by this factor about its vertex centroid, in (0, 1].
  double shrink = 1.0;
  /// Clipping: axis 0/1/2 = x/y/z, -1 = none. Cells whose vertex centroid is not on the
  /// kept side (below `clip_value`, or above it when `clip_keep_above`) are not drawn.
  int clip_axis = -1;
  double clip_value = 0;
  bool clip_keep_above = false;
  bool edges = true;  ///< draw polygon edges (dark lines)
  /// Values of `color_by` whose polygons are not drawn (e.g. label 0).
  std::vector<std::int32_t> hidden;
};

/// Renders `soup` with flat-shaded polygons coloured by `style.color_by` (and the legend of
/// the values drawn, at most 24 entries), plus the contours of `sections` if not null.
/// Cells must be consecutive polygons. Throws xsect::InputError if the array is missing,
/// nothing is left to draw after clipping, or the PNG cannot be written.
void render_stage_png(const meshing::PolygonSoup& soup, const StageStyle& style,
                      const sections::SectionSet* sections, const RenderOptions& opt,
                      const std::string& png_path);

/// A distinct colour for category `i` (golden-ratio hues), for ids without a colour table.
std::array<double, 3> category_color(std::int64_t i);

}  // namespace xsect::render

namespace xsect::render {
/// The entry points, as one table for a program that loads the module with dlopen.
struct Api {
  decltype(&xsect::render::parse_view) parse_view;
  decltype(&xsect::render::render_png) render_png;
  decltype(&xsect::render::render_stage_png) render_stage_png;
  decltype(&xsect::render::category_color) category_color;
};
}  // namespace xsect::render

/// The module's table (stable C name for dlsym; `_v1`: bump when Api changes).
extern "C" const xsect::render::Api* xsect_render_api_v1();
