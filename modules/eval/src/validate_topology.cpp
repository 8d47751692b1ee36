// xsect::eval combinatorial checks: closed, oriented; the issue sink.
#include <algorithm>
#include <unordered_map>

#include "validate_internal.h"

namespace xsect::eval::detail {

void IssueSink::add(const std::string& check, const std::string& key, const std::string& where,
                    const std::string& message) {
  auto it = std::find_if(counts_.begin(), counts_.end(),
                         [&](const Count& c) { return c.check == check && c.key == key; });
  if (it == counts_.end()) it = counts_.insert(counts_.end(), Count{check, key, 0});
  if (++it->n <= max_) out_.push_back({check, where, message});
}

void IssueSink::flush() {
  for (Count& c : counts_)
    if (c.n > max_) {
      out_.push_back({c.check, c.key, "... and " + std::to_string(c.n - max_) + " more"});
      c.n = max_;
    }
}

bool check_closed_oriented(const meshing::LabelSurface& s, const std::string& where,
                           IssueSink& sink) {
  // key (min, max) -> {#min->max, #max->min}
  std::unordered_map<std::uint64_t, std::array<std::size_t, 2>> count;
  count.reserve(3 * s.triangles.size());
  for (const auto& t : s.triangles)
    for (int k = 0; k < 3; ++k) {
      const auto a = static_cast<std::uint32_t>(t[k]), b = static_cast<std::uint32_t>(t[(k + 1) % 3]);
      if (a == b) continue;  // degenerate, reported by the geometry checks
      const std::uint64_t key = (std::uint64_t(std::min(a, b)) << 32) | std::max(a, b);
      ++count[key][a < b ? 0 : 1];
    }
  std::vector<std::pair<std::uint64_t, std::array<std::size_t, 2>>> sorted(count.begin(), count.end());
  std::sort(sorted.begin(), sorted.end());
  bool closed = true, oriented = true;
  auto at = [&](std::uint32_t v) {
    const Point3& p = s.vertices[v];
    return "(" + std::to_string(p.x) + ", " + std::to_string(p.y) + ", " + std::to_string(p.z) + ")";
  };
  for (const auto& [key, c] : sorted) {
    const auto a = static_cast<std::uint32_t>(key >> 32), b = static_cast<std::uint32_t>(key);
    const std::string edge = "edge " + at(a) + "-" + at(b);
    if ((c[0] + c[1]) % 2 == 1) {
      closed = false;
      sink.add("closed", where, where,
               edge + " is used by " + std::to_string(c[0] + c[1]) + " triangle(s) (a hole)");
    } else if (c[0] != c[1]) {
      oriented = false;
      sink.add("oriented", where, where,
               edge + " is traversed " + std::to_string(c[0]) + " times one way and " +
                   std::to_string(c[1]) + " the other (a flipped triangle)");
    }
  }
  return closed && oriented;
}

}  // namespace xsect::eval::detail
