// read_sections_any: dispatch on the file extension (case-insensitive).
#include <algorithm>
#include <cctype>

#include "xsect/common/errors.h"
#include "xsect/sections/io.h"

namespace xsect::sections {

SectionSet read_sections_any(const std::string& path, ReadNotes* notes) {
  const auto dot = path.find_last_of('.');
  const auto slash = path.find_last_of('/');
  std::string ext = (dot == std::string::npos || (slash != std::string::npos && dot < slash))
                        ? std::string()
                        : path.substr(dot + 1);
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char ch) { return static_cast<char>(std::tolower(ch)); });
  if (ext == "json") return read_sections_json(path, notes);
  if (ext == "csl") return read_csl(path, notes);
  if (ext == "contour") return read_contour(path, notes);
  throw InputError(path, std::nullopt, "",
                   ext.empty() ? "no file extension" : "unsupported extension '." + ext + "'",
                   "expected .json (sections JSON v1), .csl or .contour");
}

}  // namespace xsect::sections
