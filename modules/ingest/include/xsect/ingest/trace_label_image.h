#pragma once
/// xsect::ingest pixel-edge contour tracing (DESIGN.md §4): a 2D label image with a known
/// mask -> the known region and the labelled polygons of one section, in (u, v) mm.
/// Plain data only; no ITK here (testable on plain arrays). Implementation:
/// src/trace_label_image.cpp, documented in docs/ingest.md.
#include <cstdint>
#include <string>
#include <vector>

#include "xsect/common/geometry.h"
#include "xsect/sections/section_set.h"

namespace xsect::ingest {

/// A 2D label image. Pixel (col, row) has index row * width + col; its centre is at pixel
/// coordinates (col, row), its corners at (col ± 0.5, row ± 0.5).
struct LabelImage2D {
  int width = 0, height = 0;
  std::vector<std::int32_t> labels;  ///< width*height label values (0 = background)
  std::vector<std::uint8_t> known;   ///< empty = every pixel known; else width*height, 0 = unknown

  std::int32_t at(int col, int row) const { return labels[std::size_t(row) * width + col]; }
  bool is_known(int col, int row) const {
    return known.empty() || known[std::size_t(row) * width + col] != 0;
  }
};

struct TraceOptions {
  /// --simplify PX: Douglas–Peucker tolerance in pixels, applied once per chain (so both
  /// neighbours keep sharing it). 0.5 px removes the staircase of straight pixel runs
  /// without moving a boundary by more than half a pixel. 0 = keep every pixel corner.
  double simplify_px = 0.5;
  /// --min-island PX: connected components (of one label, inside the known region) with
  /// fewer pixels are merged into the neighbouring label with which they share the most
  /// pixel edges (ties: the smaller label), and reported in the notes. Default 4: drops
  /// 1–3 pixel specks of segmentation noise. 0 or 1 = keep everything.
  int min_island_px = 4;
  /// --simplify-known PX (last, so aggregate initialisations {simplify, min_island} keep
  /// their meaning): the tolerance for chains between a known and an unknown pixel (the
  /// known region's boundary: a mask's edge, an ultrasound sector). It is a data extent, not
  /// a label boundary, and a 0.5 px tolerance keeps the one-pixel notches where a slanted or
  /// curved mask edge crosses pixel rows, each of which costs the reconstruction pieces.
  /// < 0 (the default): 2 x simplify_px, 1 px at the default 0.5 (0 with --simplify 0: every
  /// corner kept). Measured on five fan-frame cases (docs/ingest.md, "Pixel masks"): 4-13x
  /// faster reconstructions, mean Dice +0.02 (from -0.010 to +0.079).
  double simplify_known_px = -1;
};

/// Pixel spacing and the in-plane frame the output is expressed in: the (u, v) origin is
/// the centre of pixel (0, 0), u runs along columns, v along rows.
struct PixelGrid2D {
  double spacing_col_mm = 1.0;  ///< distance between column centres (along u)
  double spacing_row_mm = 1.0;  ///< distance between row centres (along v)
};

/// Counts for reports and tests.
struct TraceStats {
  std::size_t junctions = 0;       ///< lattice points where 3 or 4 distinct values meet
  std::size_t bridges = 0;         ///< diagonal (checkerboard-type) corners resolved by the rule
  std::size_t chains = 0;          ///< chains between junctions, plus closed loops
  std::size_t corner_points = 0;   ///< chain points before simplification
  std::size_t kept_points = 0;     ///< chain points after simplification
  std::size_t refinements = 0;     ///< points re-inserted to undo a topology change
  std::size_t islands_merged = 0;  ///< components removed by min_island_px
};

/// One label component merged away by TraceOptions::min_island_px (never silent: the
/// ingest entry points turn these into notes or an island list, see ingest.h).
struct MergedIsland {
  std::string section;          ///< section id (filled by the ingest readers; "" from trace_label_image)
  std::int32_t label = 0;       ///< the island's label
  std::int32_t into = 0;        ///< the label it was merged into (-1: unknown, never happens for known pixels)
  std::size_t pixels = 0;       ///< its size
  double area_mm2 = 0;          ///< pixels · spacing_col · spacing_row
  double centre_col = 0, centre_row = 0;  ///< mean pixel centre, pixel coordinates
  double u_mm = 0, v_mm = 0;    ///< the same in (u, v) mm
  int min_island_px = 0;        ///< the threshold that removed it
};

/// "island of label 3 (2 px, 2.00 mm², centre at pixel (41.5, 17.0), (u, v) = (20.750, 8.500) mm)
/// merged into label 0 (min island 4 px)" (without the section).
std::string describe(const MergedIsland& island);

struct TracedImage {
  /// Known region: one polygon with holes per connected component of known pixels.
  std::vector<Polygon2WithHoles> known;
  /// One region per connected component of a non-zero label (label 0 is implied by the
  /// known region, sections::Section). Outer rings counter-clockwise, holes clockwise.
  std::vector<sections::Region> regions;
  std::vector<MergedIsland> islands;  ///< components merged by min_island_px, in component order
  TraceStats stats;
};

/// Traces the boundaries between pixels of different values (unknown, i.e. outside the
/// mask or outside the image, is a value of its own) as one planar graph on the pixel
/// corner lattice, simplifies each chain between junctions once, and assembles the known
/// region and one polygon with holes per connected label component from the shared chains,
/// so neighbouring regions and the known region share their boundary vertices bit for bit.
///
/// Diagonal rule (fixed): at a lattice point where two diagonally opposite pixels have the
/// same value and the other two differ from it, that diagonal pair is connected (8-
/// connectivity through the corner) and the other two pixels lose the corner triangle of
/// area 1/8 px between the midpoints of the two pixel edges (so no ring touches itself).
/// If both diagonals are equal pairs (a two-value checkerboard), the pair with the smaller
/// value is connected; unknown counts as larger than every label, so known pixels connect.
///
/// Guarantees: every output ring is simple, rings of one polygon are disjoint, holes lie
/// inside their outer ring, regions do not overlap and cover the known region except
/// label 0, and no simplified chain crosses or touches another or itself (checked with
/// exact integer predicates on the half-pixel lattice; offending shortcuts are refined by
/// re-inserting their farthest original point until the check passes). Every output
/// vertex is within simplify_px pixels of the pixel-edge boundary (up to refinement,
/// which only moves it closer).
///
/// Coordinates: lattice point (col ± 0.5, row ± 0.5) -> u = (col ± 0.5)·spacing_col_mm,
/// v = (row ± 0.5)·spacing_row_mm, one rounding per coordinate (monotone, so the exact
/// checks on the lattice carry over except for near-collinear triples at ~1e-16 relative).
/// \pre img.labels.size() == width*height, known empty or the same size, labels >= 0
/// Throws xsect::InputError (file "", field "labels") if the image is empty or a label is
/// negative. Cost: O(W·H) for the graph plus O(S log S)-ish for the crossing check of S
/// simplified segments (uniform grid); memory O(W·H). Limitation: width, height < 2^28.
TracedImage trace_label_image(const LabelImage2D& img, const PixelGrid2D& grid = {},
                              const TraceOptions& opt = {});

}  // namespace xsect::ingest
