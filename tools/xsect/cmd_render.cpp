// xsect render OUTDIR -o picture.png: offscreen picture of a reconstruction's label surfaces.
#include <unistd.h>

#include <cstdlib>
#include <fstream>
#include <filesystem>
#include <map>
#include <regex>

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
};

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

int run(const RenderArgs& a) {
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
  xsect::render::RenderOptions opt;
  opt.view = xsect::render::parse_view(a.view);
  opt.width = a.width;
  opt.height = a.height;
  opt.opacity = a.opacity;
  opt.legend = !a.no_legend;
  opt.title = a.title;
  ensure_display();
  xsect::render::render_png(scene, a.sections ? &*secs : nullptr, opt, a.png);
  if (!xsect::cli::globals().quiet) std::printf("picture: %s\n", a.png.c_str());
  return 0;
}

xsect::cli::Register reg{60, [](CLI::App& app) -> std::function<int()> {
  auto a = std::make_shared<RenderArgs>();
  auto* c = app.add_subcommand(
      "render", "offscreen picture (PNG) of a reconstruction's label surfaces in label colours");
  c->add_option("outdir", a->outdir, "output folder of 'xsect reconstruct'")->required();
  c->add_option("-o,--output", a->png, "PNG file to write")->required();
  c->add_option("--view", a->view, "camera: iso|axial|sagittal|coronal (LPS, radiological)")
      ->check(CLI::IsMember({"iso", "axial", "sagittal", "coronal"}))
      ->capture_default_str();
  c->add_flag("--sections", a->sections, "draw the input contours (from OUTDIR/sections.json)");
  c->add_option("--width", a->width, "picture width in pixels")->check(CLI::Range(64, 8192))->capture_default_str();
  c->add_option("--height", a->height, "picture height in pixels")->check(CLI::Range(64, 8192))->capture_default_str();
  c->add_option("--opacity", a->opacity, "surface opacity")->check(CLI::Range(0.05, 1.0))->capture_default_str();
  c->add_option("--title", a->title, "text drawn top-left");
  c->add_flag("--no-legend", a->no_legend, "no label legend");
  c->footer("Works headless: without DISPLAY it re-runs itself under xvfb-run -a.");
  return [a] { return run(*a); };
}};

}  // namespace
