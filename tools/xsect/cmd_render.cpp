// xsect render OUTDIR -o picture.png: offscreen picture of a reconstruction's label surfaces.
#include <dlfcn.h>
#include <unistd.h>

#include <cstdlib>
#include <fstream>
#include <filesystem>
#include <map>
#include <regex>
#include <set>
#include <tuple>
#include <cmath>

#include "xsect/command.h"
#include "xsect/common/errors.h"
#include "xsect/io/mesh_io.h"
#include "xsect/render/render.h"
#include "xsect/sections/io.h"

namespace fs = std::filesystem;

namespace {

struct RenderArgs {
  std::string outdir, png, view = "iso";
  bool sections = false, no_legend = false;
  int width = 1200, height = 900;
  double opacity = 1.0;
  std::string title;
  // stage files (xsect reconstruct --dump-stages)
  std::string color_by, clip, labels;
  double shrink = 0.9;
  std::vector<int> hide;
};

/// The render module, loaded on first use from the executable's directory (render.h: it is
/// not linked, so the other commands do not load VTK's rendering libraries).
const xsect::render::Api& render_api() {
  static const xsect::render::Api* api = [] {
    std::error_code ec;
    const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
    const fs::path lib = (ec ? fs::path(".") : exe.parent_path()) / "libxsect_render.so";
    void* h = ::dlopen(lib.c_str(), RTLD_NOW | RTLD_LOCAL);
    if (!h) {
      const char* e = ::dlerror();
      throw xsect::InputError(lib.string(), std::nullopt, "", std::string("cannot load the render module: ") + (e ? e : "?"),
                              "it is built beside the xsect executable (CMake target xsect_render)");
    }
    using Entry = const xsect::render::Api* (*)();
    auto entry = reinterpret_cast<Entry>(::dlsym(h, "xsect_render_api_v1"));
    if (!entry)
      throw xsect::InputError(lib.string(), std::nullopt, "", "not an xsect render module (no xsect_render_api_v1)",
                              "rebuild xsect and its render module together");
    return entry();
  }();
  return *api;
}

// VTK 9.1 on Debian is an X11-only build: without a display, re-run this process under
// xvfb-run (a virtual X server) so the command works headless, as users expect.
void ensure_display() {
  const char* d = std::getenv("DISPLAY");
  if (d && *d) return;
  if (std::getenv("XSECT_UNDER_XVFB"))
    throw xsect::InputError("", std::nullopt, "", "no X display even under xvfb-run",
                            "check the xvfb installation (apt-get install xvfb xauth)");
  std::string exe;
  std::error_code ec;
  exe = fs::read_symlink("/proc/self/exe", ec).string();
  if (ec || exe.empty())
    throw xsect::InputError("", std::nullopt, "", "no display (DISPLAY unset)",
                            "run under 'xvfb-run -a xsect render ...'");
  std::ifstream cmdline("/proc/self/cmdline", std::ios::binary);
  std::vector<std::string> args;
  for (std::string a; std::getline(cmdline, a, '\0');) args.push_back(a);
  std::vector<char*> argv;
  static std::string xvfb = "xvfb-run", dash_a = "-a";
  argv.push_back(xvfb.data());
  argv.push_back(dash_a.data());
  argv.push_back(exe.data());
  for (std::size_t i = 1; i < args.size(); ++i) argv.push_back(args[i].data());
  argv.push_back(nullptr);
  ::setenv("XSECT_UNDER_XVFB", "1", 1);
  ::execvp("xvfb-run", argv.data());
  throw xsect::InputError("", std::nullopt, "", "no display (DISPLAY unset) and xvfb-run not found",
                          "apt-get install xvfb xauth, or set DISPLAY");
}

xsect::render::RenderOptions render_options(const RenderArgs& a) {
  xsect::render::RenderOptions opt;
  opt.view = render_api().parse_view(a.view);
  opt.width = a.width;
  opt.height = a.height;
  opt.opacity = a.opacity;
  opt.legend = !a.no_legend;
  opt.title = a.title;
  return opt;
}

/// "z<12.5" / "x>0" (also "z=12.5", meaning "z<12.5") -> axis, value, keep-above.
void parse_clip(const std::string& c, xsect::render::StageStyle& st) {
  const std::size_t k = c.find_first_of("<>=");
  if (c.size() < 3 || k != 1 || (c[0] != 'x' && c[0] != 'y' && c[0] != 'z'))
    throw xsect::InputError("", std::nullopt, "--clip", "expected AXIS<VALUE or AXIS>VALUE, got '" + c + "'",
                            "e.g. --clip 'z<10' keeps the cells whose centroid has z < 10");
  std::size_t used = 0;
  double v = 0;
  try {
    v = std::stod(c.substr(2), &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used == 0 || used != c.size() - 2 || !std::isfinite(v))
    throw xsect::InputError("", std::nullopt, "--clip", "not a number: '" + c.substr(2) + "'");
  st.clip_axis = c[0] - 'x';
  st.clip_value = v;
  st.clip_keep_above = c[1] == '>';
}

/// `xsect render STAGE.vtp`: one stage of the reconstruction (docs/algorithm.md).
int run_stage(const RenderArgs& a) {
  xsect::meshing::PolygonSoup soup = xsect::io::read_polygon_soup_vtp(a.outdir);
  xsect::render::StageStyle st;
  if (!a.clip.empty()) parse_clip(a.clip, st);
  st.shrink = a.shrink;
  st.color_by = a.color_by;
  // "pair": the unordered label pair of an interface region (the orientation of a region
  // decides which label is front or back, so neither alone colours an interface well).
  const xsect::meshing::PolygonSoup& view = soup;
  const auto* front = view.cell_array("label_front");
  const auto* back = view.cell_array("label_back");
  std::map<std::int32_t, std::pair<std::int32_t, std::int32_t>> pair_of;
  if (front && back && (st.color_by.empty() || st.color_by == "pair")) {
    std::map<std::pair<std::int32_t, std::int32_t>, std::int32_t> ids;
    std::vector<std::int32_t> pair(front->size());
    for (std::size_t i = 0; i < pair.size(); ++i) {
      const auto key = std::minmax((*front)[i], (*back)[i]);
      const auto it = ids.emplace(key, static_cast<std::int32_t>(ids.size())).first;
      pair[i] = it->second;
      pair_of[it->second] = key;
    }
    soup.add_cell_array("pair") = std::move(pair);
    st.color_by = "pair";
  }
  if (st.color_by.empty())
    for (const char* name : {"label", "owner"})
      if (view.cell_array(name)) {
        st.color_by = name;
        break;
      }
  if (st.color_by.empty() || !view.cell_array(st.color_by))
    throw xsect::InputError(a.outdir, std::nullopt, st.color_by.empty() ? "--color-by" : st.color_by,
                            "no such cell array to colour by",
                            "see docs/output.md for the arrays of each stage file");
  // Label colours and section names: --labels, else sections.json beside the file or one up.
  std::optional<xsect::sections::SectionSet> secs;
  std::string labels = a.labels;
  if (labels.empty()) {
    const fs::path dir = fs::absolute(a.outdir).parent_path();
    for (const fs::path& p : {dir / "sections.json", dir.parent_path() / "sections.json"})
      if (fs::exists(p)) {
        labels = p.string();
        break;
      }
  }
  if (!labels.empty()) secs = xsect::sections::read_sections_any(labels);
  if (a.sections && !secs)
    throw xsect::InputError(a.outdir, std::nullopt, "", "--sections needs a sections file",
                            "give --labels SECTIONS.json or put sections.json beside the stage folder");
  const std::vector<std::int32_t>& colour_values = *view.cell_array(st.color_by);
  std::set<std::int32_t> values(colour_values.begin(), colour_values.end());
  st.hidden.assign(a.hide.begin(), a.hide.end());
  const bool is_label = st.color_by.rfind("label", 0) == 0;
  auto label_entry = [&](std::int32_t v) {
    std::pair<std::array<double, 3>, std::string> e{render_api().category_color(v),
                                                    "label " + std::to_string(v)};
    if (v == 0) e = {{0.85, 0.85, 0.85}, "0"};
    if (secs)
      if (const auto* li = secs->find_label(v)) {
        e.first = li->color;
        e.second = std::to_string(v) + (li->name.empty() ? "" : " " + li->name);
      }
    return e;
  };
  const bool is_owner = st.color_by == "owner";
  static const char* box_names[6] = {"box x-min", "box x-max", "box y-min", "box y-max", "box z-min", "box z-max"};
  for (std::int32_t v : values) {
    xsect::render::StageStyle::Entry e;
    e.value = v;
    e.color = render_api().category_color(v);
    e.name = st.color_by + " " + std::to_string(v);
    if (is_label) {
      std::tie(e.color, e.name) = label_entry(v);
    } else if (st.color_by == "pair" && pair_of.count(v)) {
      // The colour of the higher label; two tissues: the mean of their colours.
      const auto [l0, l1] = pair_of.at(v);
      const auto e0 = label_entry(l0), e1 = label_entry(l1);
      e.color = e1.first;
      if (l0 != 0)
        for (int k = 0; k < 3; ++k) e.color[k] = 0.5 * (e0.first[k] + e1.first[k]);
      e.name = e0.second + " | " + e1.second;
    } else if (is_owner) {
      if (v < 0 && v >= -6) {
        const double g = 0.55 + 0.06 * double(-v);
        e.color = {g, g, g};
        e.name = box_names[-v - 1];
      } else if (secs && v >= 0 && std::size_t(v) < secs->sections.size()) {
        e.name = "section " + secs->sections[std::size_t(v)].id;
      }
    }
    st.colors.push_back(e);
  }
  const xsect::render::RenderOptions opt = render_options(a);
  ensure_display();
  render_api().render_stage_png(soup, st, a.sections ? &*secs : nullptr, opt, a.png);
  if (!xsect::cli::globals().quiet) std::printf("picture: %s\n", a.png.c_str());
  return 0;
}

int run(const RenderArgs& a) {
  xsect::cli::check_output_file_folder(a.png);  // before VTK (its writer only logs, in colour)
  if (fs::is_regular_file(a.outdir) && fs::path(a.outdir).extension() == ".vtp") return run_stage(a);
  if (!a.color_by.empty() || !a.clip.empty() || !a.labels.empty() || !a.hide.empty())
    throw xsect::InputError(a.outdir, std::nullopt, "", "--color-by, --clip, --hide and --labels apply to stage files",
                            "give a stage .vtp written by 'xsect reconstruct --dump-stages'");
  if (!fs::is_directory(a.outdir))
    throw xsect::InputError(a.outdir, std::nullopt, "", "not a folder",
                            "give the output folder of 'xsect reconstruct'");
  // Label table (names, colours) and sections from OUTDIR/sections.json when present.
  std::optional<xsect::sections::SectionSet> secs;
  const fs::path sj = fs::path(a.outdir) / "sections.json";
  if (fs::exists(sj)) secs = xsect::sections::read_sections_json(sj.string());
  if (a.sections && !secs)
    throw xsect::InputError(sj.string(), std::nullopt, "", "--sections needs this file",
                            "it is written by 'xsect reconstruct'");
  // One surface per label: prefer vtp, then ply, stl, obj.
  const std::regex re(R"(label_(\d+)\.(vtp|ply|stl|obj))");
  const std::map<std::string, int> rank{{"vtp", 0}, {"ply", 1}, {"stl", 2}, {"obj", 3}};
  std::map<int, std::pair<int, fs::path>> best;
  for (const auto& e : fs::directory_iterator(a.outdir)) {
    std::smatch m;
    const std::string name = e.path().filename().string();
    if (!std::regex_match(name, m, re)) continue;
    const int label = std::stoi(m[1]);
    const int r = rank.at(m[2]);
    auto it = best.find(label);
    if (it == best.end() || r < it->second.first) best[label] = {r, e.path()};
  }
  if (best.empty())
    throw xsect::InputError(a.outdir, std::nullopt, "", "no label_<id>.(vtp|ply|stl|obj) files",
                            "give the output folder of 'xsect reconstruct'");
  std::vector<xsect::render::SceneSurface> scene;
  for (const auto& [label, rp] : best) {
    xsect::render::SceneSurface s;
    s.surface = xsect::io::read_label_surface(rp.second.string());
    s.surface.label = label;
    s.name = "label " + std::to_string(label);
    if (secs)
      if (const auto* li = secs->find_label(label)) {
        s.color = li->color;
        if (!li->name.empty()) s.name = std::to_string(label) + " " + li->name;
      }
    scene.push_back(std::move(s));
  }
  const xsect::render::RenderOptions opt = render_options(a);
  ensure_display();
  render_api().render_png(scene, a.sections ? &*secs : nullptr, opt, a.png);
  if (!xsect::cli::globals().quiet) std::printf("picture: %s\n", a.png.c_str());
  return 0;
}

xsect::cli::Register reg{60, [](CLI::App& app) -> std::function<int()> {
  auto a = std::make_shared<RenderArgs>();
  auto* c = app.add_subcommand(
      "render", "offscreen picture (PNG) of a reconstruction's label surfaces in label colours");
  c->add_option("outdir", a->outdir,
                "output folder of 'xsect reconstruct', or a stage file (.vtp) of its --dump-stages")
      ->required();
  c->add_option("-o,--output", a->png, "PNG file to write")->required()->check(xsect::cli::nonempty_path());
  c->add_option("--view", a->view, "camera: iso|axial|sagittal|coronal (LPS, radiological)")
      ->check(CLI::IsMember({"iso", "axial", "sagittal", "coronal"}))
      ->capture_default_str();
  c->add_flag("--sections", a->sections, "draw the input contours (from OUTDIR/sections.json)");
  c->add_option("--width", a->width, "picture width in pixels")->check(CLI::Range(64, 8192))->capture_default_str();
  c->add_option("--height", a->height, "picture height in pixels")->check(CLI::Range(64, 8192))->capture_default_str();
  c->add_option("--opacity", a->opacity, "surface opacity")->check(CLI::Range(0.05, 1.0))->capture_default_str();
  c->add_option("--title", a->title, "text drawn top-left");
  c->add_flag("--no-legend", a->no_legend, "no label legend");
  c->add_option("--color-by", a->color_by,
                "stage file: integer cell array giving the colour (label, owner, cell, piece, "
                "label_front, label_back, region) or 'pair' (the two labels of an interface "
                "region); default: pair for interface regions, else label, else owner");
  c->add_option("--shrink", a->shrink, "stage file: scale each cell about its centroid (1 = none)")
      ->check(CLI::Range(0.05, 1.0))
      ->capture_default_str();
  c->add_option("--clip", a->clip,
                "stage file: draw only the cells whose centroid satisfies AXIS<VALUE or "
                "AXIS>VALUE (AXIS x, y or z; quote it for the shell)");
  c->add_option("--hide", a->hide,
                "stage file: values of the colour array not to draw (repeatable), e.g. "
                "--hide 0 leaves out the background label cells");
  c->add_option("--labels", a->labels,
                "stage file: sections file giving label colours and section names (default: "
                "sections.json beside the stage file's folder or in it)");
  c->footer("Works headless: without DISPLAY it re-runs itself under xvfb-run -a.\n"
            "Stage files: docs/algorithm.md shows one picture per stage.");
  return [a] { return run(*a); };
}};

}  // namespace
