// Summary of the islands merged by --min-island (ingest.h): thousands of one-line notes
// (1,211 for the frog volume) hide everything else on stderr, so the CLI prints this
// summary and writes the full list to a file.
#include <algorithm>
#include <cstdio>
#include <map>
#include <set>
#include <sstream>

#include "xsect/ingest/ingest.h"

namespace xsect::ingest {
namespace {
const char* plural(std::size_t n) { return n == 1 ? "" : "s"; }
}  // namespace

std::string summarize_islands(const std::vector<MergedIsland>& islands, std::size_t largest) {
  if (islands.empty()) return "";
  struct Sum {
    std::size_t count = 0, pixels = 0;
    double area = 0;
    std::set<std::string> sections;
  };
  Sum all;
  std::map<std::int32_t, Sum> per_label;
  std::map<std::string, std::size_t> per_section;
  std::set<int> thresholds;
  for (const MergedIsland& m : islands) {
    for (Sum* s : {&all, &per_label[m.label]}) {
      ++s->count;
      s->pixels += m.pixels;
      s->area += m.area_mm2;
      s->sections.insert(m.section);
    }
    ++per_section[m.section];
    thresholds.insert(m.min_island_px);
  }
  std::ostringstream o;
  char buf[200];
  std::snprintf(buf, sizeof buf, "%zu island%s merged (%zu px, %.2f mm² in all) in %zu section%s",
                all.count, plural(all.count), all.pixels, all.area, all.sections.size(),
                plural(all.sections.size()));
  o << buf << " (min island";
  for (int t : thresholds) o << " " << t;
  o << " px)\n";
  for (const auto& [label, s] : per_label) {
    std::snprintf(buf, sizeof buf, "  label %d: %zu island%s, %zu px, %.2f mm², in %zu section%s\n",
                  label, s.count, plural(s.count), s.pixels, s.area, s.sections.size(),
                  plural(s.sections.size()));
    o << buf;
  }
  std::vector<std::pair<std::size_t, std::string>> busiest;
  for (const auto& [sec, n] : per_section) busiest.push_back({n, sec});
  std::stable_sort(busiest.begin(), busiest.end(),
                   [](const auto& a, const auto& b) { return a.first > b.first; });
  o << "  most islands:";
  for (std::size_t i = 0; i < busiest.size() && i < 5; ++i)
    o << (i ? ", " : " ") << "'" << busiest[i].second << "' " << busiest[i].first;
  o << "\n";
  std::vector<const MergedIsland*> big;
  for (const MergedIsland& m : islands) big.push_back(&m);
  std::stable_sort(big.begin(), big.end(),
                   [](const MergedIsland* a, const MergedIsland* b) { return a->pixels > b->pixels; });
  for (std::size_t i = 0; i < big.size() && i < largest; ++i)
    o << "  largest: section '" << big[i]->section << "': " << describe(*big[i]) << "\n";
  return o.str();
}

}  // namespace xsect::ingest
