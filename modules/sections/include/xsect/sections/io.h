#pragma once
/// xsect::sections I/O: the formats sections come in and go out as.
///  - Sections JSON v1 (our interchange format, docs/sections-json.md): read + write,
///    writing then reading gives the same sections bit for bit.
///  - CSL (header CSLC), the contour format of other cross-section tools: read.
///  - CycleGrouping `.contour` (planes a b c d, labelled edge graphs): read.
/// Readers throw xsect::InputError naming the file, section and problem. Readers do not
/// validate geometry; call validate_sections() (validate.h) on the result.
#include <string>
#include <vector>

#include "xsect/sections/section_set.h"

namespace xsect::sections {

/// Notes a reader or a repair produced (e.g. "projected 12 vertices, largest deviation
/// 0.012 mm"). Never silent: the CLI prints them on stderr.
struct ReadNotes {
  std::vector<std::string> messages;
};

SectionSet read_sections_json(const std::string& path, ReadNotes* notes = nullptr);
SectionSet parse_sections_json(const std::string& text, const std::string& source_name,
                               ReadNotes* notes = nullptr);
void write_sections_json(const SectionSet& s, const std::string& path);
std::string sections_to_json(const SectionSet& s);

SectionSet read_csl(const std::string& path, ReadNotes* notes = nullptr);
SectionSet read_contour(const std::string& path, ReadNotes* notes = nullptr);

/// Dispatch on the extension: .json, .csl, .contour. Throws InputError otherwise.
SectionSet read_sections_any(const std::string& path, ReadNotes* notes = nullptr);

}  // namespace xsect::sections
