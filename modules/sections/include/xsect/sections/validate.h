#pragma once
/// xsect::sections input validation (exact predicates inside). What is repaired and what
/// is refused is documented in docs/sections.md; every repair is reported in the notes.
#include <string>

#include "xsect/sections/io.h"
#include "xsect/sections/section_set.h"

namespace xsect::sections {

struct ValidateOptions {
  /// |u|, |v| within this of 1 and |u.v| below it: re-orthonormalised (Gram-Schmidt,
  /// reported); beyond it: InputError.
  double axis_repair_tolerance = 1e-3;
};

/// Checks and repairs `s` in place; throws InputError (naming `source_name`, the section
/// and the field) on the first problem it cannot repair. Repairs are appended to `notes`.
void validate_sections(SectionSet& s, const std::string& source_name,
                       ReadNotes* notes = nullptr, const ValidateOptions& opt = {});

}  // namespace xsect::sections
