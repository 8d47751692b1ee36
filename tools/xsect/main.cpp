// xsect command-line tool: labelled cross-sections -> labelled 3D surface meshes.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <new>

#include "xsect/command.h"
#include "xsect/common/errors.h"

namespace xsect::cli {

Globals& globals() {
  static Globals g;
  return g;
}

void note(const std::string& msg) {
  if (!globals().quiet) std::cerr << "xsect: note: " << msg << "\n";
}

const CLI::Validator& nonempty_path() {
  static const CLI::Validator v(
      [](std::string& s) { return s.empty() ? std::string("empty path") : std::string(); }, "PATH");
  return v;
}

void make_output_folder(const std::string& dir) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec || !std::filesystem::is_directory(dir))
    throw xsect::InputError(dir, std::nullopt, "", "cannot create the output folder",
                            ec ? ec.message() : "a file of that name exists");
}

void check_output_file_folder(const std::string& file) {
  const std::filesystem::path parent = std::filesystem::path(file).parent_path();
  if (std::filesystem::is_directory(file))
    throw xsect::InputError(file, std::nullopt, "", "is a folder, expected a file name");
  if (parent.empty()) return;  // the working directory
  std::error_code ec;
  if (!std::filesystem::is_directory(parent, ec))
    throw xsect::InputError(file, std::nullopt, "",
                            "cannot write: '" + parent.string() + "' " +
                                (std::filesystem::exists(parent, ec) ? "is not a folder" : "does not exist"),
                            "give a file in an existing folder");
}

Progress stderr_progress() {
  if (globals().quiet) return {};
  struct State {
    std::string stage;
    int last_pct = -1;
    std::chrono::steady_clock::time_point last{};
  };
  auto st = std::make_shared<State>();
  Progress p;
  p.on_step = [st](std::string_view stage, double f) {
    const int pct = static_cast<int>(std::clamp(f, 0.0, 1.0) * 100.0);
    const auto now = std::chrono::steady_clock::now();
    const bool new_stage = stage != st->stage;
    if (!new_stage && pct == st->last_pct) return;
    if (!new_stage && pct != 100 && now - st->last < std::chrono::milliseconds(250)) return;
    st->stage = std::string(stage);
    st->last_pct = pct;
    st->last = now;
    std::fprintf(stderr, "[%.*s] %d%%\n", static_cast<int>(stage.size()), stage.data(), pct);
  };
  return p;
}

}  // namespace xsect::cli

int main(int argc, char** argv) {
  using namespace xsect::cli;
  CLI::App app{"xsect " XSECT_VERSION
               ": reconstruct labelled 3D surface meshes from labelled planar cross-sections\n"
               "(Barequet & Vaxman, SGP 2009). World coordinates are LPS millimetres."};
  app.set_version_flag("--version", "xsect " XSECT_VERSION);
  app.add_flag("-q,--quiet", globals().quiet, "no progress or notes on stderr");
  app.require_subcommand(1);
  auto& reg = registry();
  std::stable_sort(reg.begin(), reg.end(),
                   [](const Entry& a, const Entry& b) { return a.order < b.order; });
  std::vector<std::pair<CLI::App*, std::function<int()>>> actions;
  for (auto& e : reg) {
    const std::size_t before = app.get_subcommands({}).size();
    auto action = e.setup(app);
    auto subs = app.get_subcommands({});
    actions.emplace_back(subs.size() > before ? subs.back() : nullptr, std::move(action));
  }
  // `-q` is accepted after every subcommand too (`xsect phantom spheres ... -q`, nested ones
  // included), not only before it.
  std::function<void(CLI::App*)> add_quiet = [&](CLI::App* sub) {
    if (!sub->get_option_no_throw("--quiet"))
      sub->add_flag("-q,--quiet", globals().quiet, "no progress or notes on stderr");
    for (CLI::App* s : sub->get_subcommands({})) add_quiet(s);
  };
  for (auto& [sub, action] : actions)
    if (sub) add_quiet(sub);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;
  }
  try {
    for (auto& [sub, action] : actions)
      if (sub && sub->parsed()) return action();
    return 2;
  } catch (const xsect::InputError& e) {
    std::cerr << "xsect: error: " << e.what() << "\n";
    return 1;
  } catch (const CLI::Error& e) {
    std::cerr << "xsect: usage error: " << e.what() << "\n";
    return 2;
  } catch (const xsect::InternalError& e) {
    std::cerr << "xsect: " << e.what() << " (please report this)\n";
    return 1;
  } catch (const std::bad_alloc&) {
    std::cerr << "xsect: error: out of memory\n";
    return 1;
  } catch (const std::exception& e) {
    std::cerr << "xsect: error: " << e.what() << "\n";
    return 1;
  }
}
