#pragma once
/// xsect::UnionFind — disjoint sets over 0..n-1 whose root is the smallest member (so a
/// set's id is its first element in index order: raster order for pixels, index order for
/// triangles). Path halving, no ranks. Header-only (xsect::common): used from ingest (pixel
/// regions), meshing (triangle components) and fairing (the nesting guard's groups).
#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <numeric>
#include <vector>

namespace xsect {

class UnionFind {
 public:
  explicit UnionFind(std::size_t n) : parent_(n) { std::iota(parent_.begin(), parent_.end(), 0); }
  std::size_t size() const { return parent_.size(); }
  std::int32_t find(std::int32_t x) {
    while (parent_[std::size_t(x)] != x) x = parent_[std::size_t(x)] = parent_[std::size_t(parent_[std::size_t(x)])];
    return x;
  }
  /// Merges the sets of a and b; false when they were one set already.
  bool unite(std::int32_t a, std::int32_t b) {
    a = find(a), b = find(b);
    if (a == b) return false;
    parent_[std::size_t(std::max(a, b))] = std::min(a, b);
    return true;
  }

 private:
  std::vector<std::int32_t> parent_;
};

}  // namespace xsect
