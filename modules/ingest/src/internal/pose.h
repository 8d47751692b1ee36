#pragma once
// Private to xsect::ingest: pixel axes -> section plane, and traced image -> section.
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "xsect/common/geometry.h"
#include "xsect/ingest/trace_label_image.h"
#include "xsect/sections/io.h"
#include "xsect/sections/section_set.h"

namespace xsect::ingest::internal {

/// A section plane with pixel spacing: world(col, row) = origin + col*su*u + row*sv*v.
struct PlanePose {
  Point3 origin;
  Vector3 u, v;          ///< orthonormal
  double su = 1, sv = 1;  ///< mm per pixel along u, v
};

/// Checks and normalises the pixel axis vectors `c0` (one column step) and `c1` (one row
/// step) of a pose with origin `t`: finite, non-zero, not parallel, orthogonal up to
/// `tol` (|cos|; repaired by Gram-Schmidt and noted when above 1e-9), else InputError
/// naming file, frame and field. `rows` (image height in pixels, 0 = unknown) lets the
/// repair note state how far the last row moved.
PlanePose pose_from_axes(const Vector3& c0, const Vector3& c1, const Point3& t, double tol,
                         const std::string& file, const std::optional<std::string>& frame,
                         const std::string& field, sections::ReadNotes* notes, int rows = 0);

/// Traces `img` and places it on `pose` as section `id`. Merged islands go to `islands`
/// (section = id) when given, else they become notes "<file>: section '<id>': island ...".
/// An image without a known pixel gives no section (std::nullopt) and a note saying it was
/// skipped.
std::optional<sections::Section> section_from_image(const LabelImage2D& img, const PlanePose& pose,
                                     const std::string& id, const TraceOptions& opt,
                                     const std::string& file, sections::ReadNotes* notes,
                                     std::vector<MergedIsland>* islands);

/// Default colour of label `id` (a fixed palette, so colours are stable across runs).
std::array<double, 3> default_color(sections::Label id);

/// The common end of every reader that traces images into `out`: InputError naming `path`
/// if no frame or slice gave a section; else, when the input had no label table
/// (`add_labels`), one entry per label in `found` ("label_<id>", default_color).
void finish_traced_sections(sections::SectionSet& out, const std::set<sections::Label>& found,
                            bool add_labels, const std::string& path);

/// --every N (IngestOptions::every): whether the i-th (0-based) chosen slice or frame is
/// kept (i % N == 0; N = 0 or 1 keeps all). InputError naming `path` if N < 0.
bool kept_by_every(std::size_t i, int every, const std::string& path);

}  // namespace xsect::ingest::internal
