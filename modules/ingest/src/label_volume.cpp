// 3D label volume -> sections, one per chosen slice (ingest.h). No ITK here.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <set>

#include "internal/pose.h"
#include "xsect/common/errors.h"
#include "xsect/ingest/ingest.h"
#include "xsect/ingest/label_image_io.h"

namespace xsect::ingest {

namespace {
bool ends_with_ci(std::string s, const std::string& suf) {
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return std::tolower(c); });
  return s.size() >= suf.size() && s.compare(s.size() - suf.size(), suf.size(), suf) == 0;
}
}  // namespace

bool is_label_volume_path(const std::string& p) {
  for (const char* e : {".nii", ".nii.gz", ".nrrd", ".nhdr", ".mha", ".mhd", ".inr", ".inr.gz"})
    if (ends_with_ci(p, e)) return true;
  return false;
}

sections::SectionSet sections_from_label_volume(const std::string& path, const IngestOptions& opt,
                                                sections::ReadNotes* notes,
                                                std::vector<MergedIsland>* islands) {
  const int ax = opt.axis == 'i' ? 0 : opt.axis == 'j' ? 1 : opt.axis == 'k' ? 2 : -1;
  if (ax < 0) throw InputError(path, std::nullopt, "axis", "axis must be i, j or k");
  const LabelVolume vol = read_label_volume(path);
  if (vol.size[2] < 1 || vol.file_dimension < 3)
    throw InputError(path, std::nullopt, "image",
                     "a 2D image is not a label volume", "use a frames manifest for 2D frames");
  // In-plane axes: the other two, in increasing order (i -> (j, k), j -> (i, k), k -> (i, j)).
  const int a0 = ax == 0 ? 1 : 0, a1 = ax == 2 ? 1 : 2;
  const int n = vol.size[ax];
  auto voxel = [&](int s, int p, int q) {
    int idx[3];
    idx[ax] = s, idx[a0] = p, idx[a1] = q;
    return vol.at(idx[0], idx[1], idx[2]);
  };
  auto is_unknown = [&](std::int32_t x) { return opt.unknown_value && x == *opt.unknown_value; };

  std::vector<int> chosen;
  if (!opt.slices.empty()) {
    for (int s : opt.slices) {
      if (s < 0 || s >= n)
        throw InputError(path, std::nullopt, "slices",
                         "slice " + std::to_string(s) + " out of range 0.." + std::to_string(n - 1) +
                             " on axis " + opt.axis);
      chosen.push_back(s);
    }
    std::sort(chosen.begin(), chosen.end());
    chosen.erase(std::unique(chosen.begin(), chosen.end()), chosen.end());
  } else {
    for (int s = 0; s < n; ++s) {
      bool has = false;
      for (int q = 0; q < vol.size[a1] && !has; ++q)
        for (int p = 0; p < vol.size[a0] && !has; ++p) {
          const std::int32_t x = voxel(s, p, q);
          has = x != 0 && !is_unknown(x);
        }
      if (has) chosen.push_back(s);
    }
    if (chosen.empty())
      throw InputError(path, std::nullopt, "image", "no slice along axis " + std::string(1, opt.axis) +
                                                        " holds a non-zero label");
  }
  {
    std::vector<int> kept;
    for (std::size_t i = 0; i < chosen.size(); ++i)
      if (internal::kept_by_every(i, opt.every, path)) kept.push_back(chosen[i]);
    chosen.swap(kept);
  }

  const internal::PlanePose axes = internal::pose_from_axes(
      vol.spacing[a0] * vol.direction_column(a0), vol.spacing[a1] * vol.direction_column(a1),
      vol.origin, opt.orthogonality_tolerance, path, std::nullopt, "direction", notes, vol.size[a1]);
  // The slice normal must be orthogonal to the plane too (ITK allows any invertible matrix).
  {
    const Vector3 w = vol.direction_column(ax);
    const double nw = norm(w);
    const double c = nw > 0 ? std::max(std::fabs(dot(w, axes.u)), std::fabs(dot(w, axes.v))) / nw : 1;
    if (!(c <= opt.orthogonality_tolerance))
      throw InputError(path, std::nullopt, "direction",
                       "direction cosines are not orthogonal (slice axis vs plane, cos = " +
                           std::to_string(c) + ")");
  }

  sections::SectionSet out;
  std::set<sections::Label> found;
  for (std::size_t ci = 0; ci < chosen.size(); ++ci) {
    const int s = chosen[ci];
    LabelImage2D li;
    li.width = vol.size[a0];
    li.height = vol.size[a1];
    li.labels.resize(std::size_t(li.width) * li.height);
    if (opt.unknown_value) li.known.assign(li.labels.size(), 1);
    for (int q = 0; q < li.height; ++q)
      for (int p = 0; p < li.width; ++p) {
        const std::size_t i = std::size_t(q) * li.width + p;
        const std::int32_t x = voxel(s, p, q);
        if (is_unknown(x)) {
          li.known[i] = 0;
          continue;
        }
        if (x < 0)
          throw InputError(path, std::nullopt, "image", "negative label " + std::to_string(x) +
                                                            " in slice " + std::to_string(s));
        li.labels[i] = x;
        if (x != 0) found.insert(x);
      }
    int idx[3] = {0, 0, 0};
    idx[ax] = s;
    internal::PlanePose pose = axes;
    pose.origin = vol.index_to_world(idx[0], idx[1], idx[2]);
    char id[32];
    std::snprintf(id, sizeof id, "%c%03d", opt.axis, s);
    if (auto sec = internal::section_from_image(li, pose, id, opt.trace, path, notes, islands))
      out.sections.push_back(std::move(*sec));
  }
  internal::finish_traced_sections(out, found, true, path);
  return out;
}

}  // namespace xsect::ingest
