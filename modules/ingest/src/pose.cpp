// Pixel axes -> section plane (internal/pose.h). No ITK, no CGAL.
#include "internal/pose.h"

#include <cmath>
#include <cstdio>

#include "xsect/common/errors.h"

namespace xsect::ingest::internal {

namespace {
bool finite(const Vector3& a) { return std::isfinite(a.x) && std::isfinite(a.y) && std::isfinite(a.z); }
std::string fmt(const char* f, double a, double b = 0) {
  char buf[160];
  std::snprintf(buf, sizeof buf, f, a, b);
  return buf;
}
}  // namespace

PlanePose pose_from_axes(const Vector3& c0, const Vector3& c1, const Point3& t, double tol,
                         const std::string& file, const std::optional<std::string>& frame,
                         const std::string& field, sections::ReadNotes* notes, int rows) {
  if (!finite(c0) || !finite(c1) || !finite(t))
    throw InputError(file, frame, field, "pose holds a non-finite number");
  const double n0 = norm(c0), n1 = norm(c1);
  if (!(n0 > 0) || !(n1 > 0))
    throw InputError(file, frame, field,
                     "singular pose: pixel axis " + std::string(n0 > 0 ? "1 (rows)" : "0 (columns)") +
                         " has zero length",
                     "columns 0 and 1 are the pixel spacing vectors");
  PlanePose p;
  p.origin = t;
  p.u = (1.0 / n0) * c0;
  p.su = n0;
  const Vector3 v1 = (1.0 / n1) * c1;
  const double c = dot(p.u, v1);
  if (!(std::fabs(c) <= tol)) {
    if (std::fabs(std::fabs(c) - 1.0) < 1e-12)
      throw InputError(file, frame, field, "singular pose: the two pixel axes are parallel");
    throw InputError(file, frame, field,
                     fmt("pixel axes are not orthogonal (cos = %.3g, repair limit %g)", c, tol),
                     "image_to_world must be a rotation times a scale, without shear");
  }
  Vector3 v = v1 - c * p.u;
  v = (1.0 / norm(v)) * v;
  p.v = v;
  p.sv = n1;  // spacing along the row axis as given
  if (std::fabs(c) > 1e-9 && notes) {
    const std::string where = file + (frame ? ": section '" + *frame + "'" : std::string());
    std::string msg = where + ": " + field + fmt(": pixel axes made orthogonal (cos was %.3g, limit %g)", c, tol);
    if (rows > 1) msg += fmt("; the last row moved by %.3g mm", norm(c1 - n1 * v) * (rows - 1));
    notes->messages.push_back(msg);
  }
  return p;
}

std::optional<sections::Section> section_from_image(const LabelImage2D& img, const PlanePose& pose,
                                     const std::string& id, const TraceOptions& opt,
                                     const std::string& file, sections::ReadNotes* notes,
                                     std::vector<MergedIsland>* islands) {
  TracedImage t;
  try {
    t = trace_label_image(img, {pose.su, pose.sv}, opt);
  } catch (const InputError& e) {
    throw InputError(file, id, e.field, e.problem, e.hint);
  }
  for (MergedIsland& m : t.islands) {
    m.section = id;
    if (islands)
      islands->push_back(m);
    else if (notes)
      notes->messages.push_back(file + ": section '" + id + "': " + describe(m));
  }
  if (t.known.empty()) {
    if (notes) notes->messages.push_back(file + ": section '" + id + "': no known pixel; skipped");
    return std::nullopt;
  }
  sections::Section s;
  s.id = id;
  s.origin = pose.origin;
  s.u = pose.u;
  s.v = pose.v;
  s.known = std::move(t.known);
  s.regions = std::move(t.regions);
  return s;
}

void finish_traced_sections(sections::SectionSet& out, const std::set<sections::Label>& found,
                            bool add_labels, const std::string& path) {
  if (out.sections.empty())
    throw InputError(path, std::nullopt, "", "no frame or slice has a known pixel",
                     "check the masks and the unknown value");
  if (add_labels)
    for (sections::Label l : found)
      out.labels.push_back({l, "label_" + std::to_string(l), default_color(l)});
}

bool kept_by_every(std::size_t i, int every, const std::string& path) {
  if (every < 0)
    throw InputError(path, std::nullopt, "--every", "must be >= 1, got " + std::to_string(every));
  return every <= 1 || i % std::size_t(every) == 0;
}

std::array<double, 3> default_color(sections::Label id) {
  // 12 well separated colours (qualitative palette), repeated.
  static const double pal[12][3] = {{0.89, 0.10, 0.11}, {0.22, 0.49, 0.72}, {0.30, 0.69, 0.29},
                                    {0.60, 0.31, 0.64}, {1.00, 0.50, 0.00}, {1.00, 1.00, 0.20},
                                    {0.65, 0.34, 0.16}, {0.97, 0.51, 0.75}, {0.40, 0.76, 0.65},
                                    {0.99, 0.55, 0.38}, {0.55, 0.63, 0.80}, {0.65, 0.85, 0.33}};
  if (id <= 0) return {0.5, 0.5, 0.5};
  const auto& c = pal[(id - 1) % 12];
  return {c[0], c[1], c[2]};
}

}  // namespace xsect::ingest::internal
