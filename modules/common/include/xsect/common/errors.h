#pragma once
/// xsect::common errors. Two kinds of failure (STYLE.md §5):
///  - InputError: bad input for the user to fix. One message shape naming the file, the
///    section and the field, plus a hint. The CLI prints what() on one line, exit code 1.
///  - InternalError: a broken invariant, i.e. our bug. Raised by XSECT_CHECK.
#include <optional>
#include <stdexcept>
#include <string>

namespace xsect {

struct InputError : std::runtime_error {
  std::string file;                       ///< input file ("" if not from a file)
  std::optional<std::string> section_id;  ///< section id, if the problem is in one
  std::string field;                      ///< offending field, e.g. "u", "regions[2].outer"
  std::string problem;                    ///< what is wrong
  std::string hint;                       ///< how to fix it (may be empty)

  InputError(std::string file_, std::optional<std::string> section_, std::string field_,
             std::string problem_, std::string hint_ = {})
      : std::runtime_error(format(file_, section_, field_, problem_, hint_)),
        file(std::move(file_)),
        section_id(std::move(section_)),
        field(std::move(field_)),
        problem(std::move(problem_)),
        hint(std::move(hint_)) {}

  /// "in.json: section 's3': field 'u': not unit length (|u| = 0.97) (hint: ...)"
  static std::string format(const std::string& file, const std::optional<std::string>& section,
                            const std::string& field, const std::string& problem,
                            const std::string& hint) {
    std::string s = file.empty() ? std::string("input") : file;
    if (section) s += ": section '" + *section + "'";
    if (!field.empty()) s += ": field '" + field + "'";
    s += ": " + problem;
    if (!hint.empty()) s += " (hint: " + hint + ")";
    return s;
  }
};

struct InternalError : std::logic_error {
  using std::logic_error::logic_error;
};

}  // namespace xsect

/// Cheap invariant check, on in release builds. Failure = our bug, never bad input.
#define XSECT_CHECK(cond, msg)                                                              \
  do {                                                                                      \
    if (!(cond))                                                                            \
      throw ::xsect::InternalError(std::string("internal error: ") + (msg) + " [" #cond "] at " + \
                                   __FILE__ + ":" + std::to_string(__LINE__));              \
  } while (0)
