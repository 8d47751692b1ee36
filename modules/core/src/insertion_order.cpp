// The order of the sections in the incremental diagram construction
// (internal/insertion_order.h).
#include "internal/insertion_order.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <deque>
#include <map>
#include <utility>

namespace xsect::core::internal {
namespace {

struct SectionSample {
  std::array<double, 4> plane{};  ///< unit normal and offset: n·y + d
  std::vector<std::array<double, 3>> points;
};

double mean_plane_distance(const SectionSample& from, const SectionSample& to) {
  if (from.points.empty()) return 0;
  double s = 0;
  for (const auto& p : from.points)
    s += std::abs(to.plane[0] * p[0] + to.plane[1] * p[1] + to.plane[2] * p[2] + to.plane[3]);
  return s / double(from.points.size());
}

}  // namespace

PiecesBySection pieces_by_section(const std::vector<Piece>& pieces) {
  PiecesBySection by_section;
  for (std::size_t i = 0; i < pieces.size(); ++i)
    if (pieces[i].section >= 0) by_section[pieces[i].section].push_back(i);
  return by_section;
}

std::vector<int> section_insertion_order(const std::vector<Piece>& pieces, const PiecesBySection& by_section,
                                         const std::vector<ExtendedImage>& images) {
  std::vector<int> seq;
  for (const auto& [s, ids] : by_section) seq.push_back(s);
  for (int s : seq)
    if (std::size_t(s) >= images.size() || images[std::size_t(s)].empty()) return seq;

  // Sample points and planes, in doubles (a heuristic: any order gives the same diagram).
  constexpr std::size_t kSamples = 64;
  std::map<int, SectionSample> sample;
  for (const auto& [s, ids] : by_section) {
    const ExtendedImage& im = images[std::size_t(s)];
    SectionSample& x = sample[s];
    const auto& pl = im.plane;
    x.plane = {CGAL::to_double(pl.a()), CGAL::to_double(pl.b()), CGAL::to_double(pl.c()),
               CGAL::to_double(pl.d())};
    const double len = std::sqrt(x.plane[0] * x.plane[0] + x.plane[1] * x.plane[1] + x.plane[2] * x.plane[2]);
    if (len > 0 && std::isfinite(len))
      for (double& c : x.plane) c /= len;
    const std::size_t n = im.contour_vertices.size();
    if (n > 0) {
      const std::size_t m = std::min(n, kSamples);
      for (std::size_t k = 0; k < m; ++k) {
        const K::Point_3& p = im.contour_vertices[k * n / m];
        x.points.push_back({CGAL::to_double(p.x()), CGAL::to_double(p.y()), CGAL::to_double(p.z())});
      }
    } else {
      const std::size_t m = std::min(ids.size(), kSamples);
      for (std::size_t k = 0; k < m; ++k) {
        const CGAL::Bbox_3& b = pieces[ids[k * ids.size() / m]].bbox;
        x.points.push_back({(b.xmin() + b.xmax()) / 2, (b.ymin() + b.ymax()) / 2, (b.zmin() + b.zmax()) / 2});
      }
    }
  }
  auto dist = [&](int a, int b) {
    if (a == b) return 0.0;
    const SectionSample& A = sample.at(a);
    const SectionSample& B = sample.at(b);
    const double d = (mean_plane_distance(A, B) + mean_plane_distance(B, A)) / 2;
    return std::isfinite(d) ? d : 0.0;
  };
  // The member of [lo, hi) farthest from `from` (the first one on ties).
  auto farthest = [&](std::size_t lo, std::size_t hi, int from) {
    int best = seq[lo];
    double bd = -1;
    for (std::size_t i = lo; i < hi; ++i) {
      const double d = dist(from, seq[i]);
      if (d > bd) bd = d, best = seq[i];
    }
    return best;
  };

  std::vector<int> order;
  order.reserve(seq.size());
  std::deque<std::pair<std::size_t, std::size_t>> groups{{0, seq.size()}};  // ranges of seq
  while (!groups.empty()) {
    const auto [lo, hi] = groups.front();
    groups.pop_front();
    if (lo >= hi) continue;
    if (hi - lo >= 3) {  // smaller groups keep their parent's order
      const int a = farthest(lo, hi, seq[lo]);
      const int b = farthest(lo, hi, a);
      std::vector<std::pair<double, int>> key;
      key.reserve(hi - lo);
      for (std::size_t i = lo; i < hi; ++i) key.emplace_back(dist(seq[i], a) - dist(seq[i], b), seq[i]);
      std::sort(key.begin(), key.end());
      for (std::size_t i = lo; i < hi; ++i) seq[i] = key[i - lo].second;
    }
    const std::size_t mid = lo + (hi - lo - 1) / 2;
    order.push_back(seq[mid]);
    groups.emplace_back(lo, mid);
    groups.emplace_back(mid + 1, hi);
  }
  return order;
}

}  // namespace xsect::core::internal
