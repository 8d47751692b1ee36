#pragma once
/// xsect::sections — agreement of intersecting sections along their common line
/// (docs/sections.md, "Crossing sections"). Sections of one object show the same label at
/// every point of the line two of them share where both are known. Polygonal contours,
/// pixel tracing and tracking error make them disagree over short stretches; the exact
/// reconstruction interpolates both and so pinches the surface there (docs/fairing.md,
/// "full: rounder"). Measured in doubles: a report for the user, it decides nothing.
#include <cstddef>
#include <string>
#include <vector>

#include "xsect/sections/section_set.h"

namespace xsect::sections {

/// One pair of sections whose planes cross.
struct CrossingPair {
  std::size_t a = 0, b = 0;   ///< section indices, a < b
  double shared_mm = 0;       ///< length of their common line inside both known regions (full
                              ///< planes: between the first and last contour crossing of either)
  double disagree_mm = 0;     ///< of that, where their labels differ
  double longest_mm = 0;      ///< the longest single stretch of disagreement
};

struct CrossingReport {
  std::size_t pairs = 0;          ///< pairs of non-parallel sections whose common line both see
  std::size_t pairs_disagreeing = 0;
  double shared_mm = 0, disagree_mm = 0, longest_mm = 0;  ///< sums; the longest stretch
  std::vector<CrossingPair> worst;  ///< up to `keep` pairs, most disagreement first
};

/// For every pair of sections with non-parallel planes (|n_a × n_b| > 1e-9: nearly parallel
/// frames share a line far away or at a grazing angle, where a pixel of difference spreads
/// over millimetres; those pairs are skipped, not measured): the labels along their common
/// line. Label 0 where a known section has no region. Cost O(S² · (E + k·E)) for S
/// sections, E ring edges per section and k crossings on a line.
CrossingReport crossing_agreement(const SectionSet& s, std::size_t keep = 5);

/// One line for the user when some pair disagrees (empty otherwise): how many pairs, how
/// much of the common lines, the worst pair by id, the longest stretch, what it does to the
/// surface. Printed as a note by `xsect convert` and `xsect reconstruct`.
std::string crossing_note(const CrossingReport& r, const SectionSet& s);

}  // namespace xsect::sections
