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

/// CLI11 check for output paths: an empty value (`-o ""`) is a usage error (exit 2), not a
/// file named "" discovered after the work.
const CLI::Validator& nonempty_path();

/// Creates the output folder DIR (and its parents) before any work is done, so a bad `-o`
/// fails at once. InputError naming DIR if it cannot be created or is a file.
void make_output_folder(const std::string& dir);

/// The folder of an output FILE must exist and be a folder (checked before the work; the
/// writers would only fail after it). InputError naming FILE otherwise.
void check_output_file_folder(const std::string& file);

}  // namespace xsect::cli
