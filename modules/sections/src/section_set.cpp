#include "xsect/sections/section_set.h"

namespace xsect::sections {

std::size_t count_vertices(const Section& s) {
  std::size_t n = 0;
  for (const auto& r : s.regions) {
    n += r.shape.outer.size();
    for (const auto& h : r.shape.holes) n += h.size();
  }
  return n;
}

std::size_t count_vertices(const SectionSet& s) {
  std::size_t n = 0;
  for (const auto& sec : s.sections) n += count_vertices(sec);
  return n;
}

}  // namespace xsect::sections
