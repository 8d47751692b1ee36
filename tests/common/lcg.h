#pragma once
// A tiny deterministic pseudo-random source for tests (Knuth's MMIX LCG): the same numbers
// on every platform and standard library, unlike std::uniform_real_distribution.
#include <cstdint>

namespace xsect::test {

/// Uniform doubles in [-1, 1) from a 64-bit linear congruential generator.
struct Lcg {
  std::uint64_t seed;
  double operator()() {
    seed = seed * 6364136223846793005ull + 1442695040888963407ull;
    return double(seed >> 11) / double(1ull << 53) * 2 - 1;
  }
};

}  // namespace xsect::test
