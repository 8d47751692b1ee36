#pragma once
/// xsect::render — offscreen VTK pictures of labelled surfaces, optionally with the input
/// sections drawn as outlines. VTK 9.1 on Debian renders through X11 only: without a
/// display the caller must run under `xvfb-run -a` (the `xsect render` command re-runs
/// itself that way when DISPLAY is unset).
#include <array>
#include <string>
#include <vector>

#include "xsect/meshing/interface_mesh.h"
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

}  // namespace xsect::render
