#pragma once
/// Self-registering subcommands. A cmd_<name>.cpp defines
///   static xsect::cli::Register reg{order, [](CLI::App& app) -> std::function<int()> {...}};
/// The setup function adds its subcommand to `app` and returns the action to run when that
/// subcommand was chosen. Actions return the exit code (0 ok); they throw InputError for
/// bad input (exit 1, one line on stderr), CLI::Error for bad usage (exit 2).
#include <CLI/CLI.hpp>

#include <functional>
#include <string>
#include <vector>

#include "xsect/common/progress.h"

namespace xsect::cli {

using Setup = std::function<std::function<int()>(CLI::App& app)>;

struct Entry {
  int order;
  Setup setup;
};

inline std::vector<Entry>& registry() {
  static std::vector<Entry> r;
  return r;
}

struct Register {
  Register(int order, Setup s) { registry().push_back({order, std::move(s)}); }
};

/// Global flags shared by all subcommands (set in main before the action runs).
struct Globals {
  bool quiet = false;
};
Globals& globals();

/// Progress that prints "[stage] NN%" on stderr, throttled, unless --quiet.
Progress stderr_progress();

/// Prints a note (warning/repair) on stderr unless --quiet: "xsect: note: ...".
void note(const std::string& msg);

}  // namespace xsect::cli
