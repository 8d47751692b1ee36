// Frames manifest (*.frames.json, docs/frames-json.md) -> sections. nlohmann-json; images
// through label_image_io.h (ITK stays in label_image_io.cpp).
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

#include <nlohmann/json.hpp>

#include "internal/pose.h"
#include "xsect/common/errors.h"
#include "xsect/ingest/ingest.h"
#include "xsect/ingest/label_image_io.h"

namespace xsect::ingest {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

struct Ctx {
  std::string file;
  std::optional<std::string> frame;
  [[noreturn]] void fail(const std::string& field, const std::string& problem,
                         const std::string& hint = {}) const {
    throw InputError(file, frame, field, problem, hint);
  }
};

std::int64_t get_int(const Ctx& c, const json& j, const std::string& field) {
  if (!j.is_number_integer() && !j.is_number_unsigned())
    c.fail(field, "expected an integer, got " + j.dump());
  return j.get<std::int64_t>();
}
std::string get_string(const Ctx& c, const json& j, const std::string& field) {
  if (!j.is_string()) c.fail(field, "expected a string, got " + j.dump());
  return j.get<std::string>();
}
double get_number(const Ctx& c, const json& j, const std::string& field) {
  if (!j.is_number()) c.fail(field, "expected a number, got " + j.dump());
  return j.get<double>();
}

/// Reads an image named by the manifest; errors name the manifest, the frame and the field.
LabelVolume read_frame_image(const Ctx& c, const fs::path& base, const std::string& rel,
                             const std::string& field) {
  const fs::path p = fs::path(rel).is_absolute() ? fs::path(rel) : base / rel;
  try {
    return read_label_volume(p.string());
  } catch (const InputError& e) {
    c.fail(field, p.string() + ": " + e.problem, e.hint);
  }
}

}  // namespace

sections::SectionSet sections_from_frames(const std::string& path, const IngestOptions& opt,
                                          sections::ReadNotes* notes,
                                          std::vector<MergedIsland>* islands) {
  Ctx c{path, std::nullopt};
  std::ifstream in(path);
  if (!in) c.fail("", "cannot open the frames manifest");
  json doc;
  try {
    doc = json::parse(in);
  } catch (const json::exception& e) {
    c.fail("", std::string("not valid JSON: ") + e.what());
  }
  if (!doc.is_object()) c.fail("", "the manifest must be a JSON object");
  if (!doc.contains("format") || doc["format"] != "xsect-frames")
    c.fail("format", "expected \"xsect-frames\"", "see docs/frames-json.md");
  if (!doc.contains("version") || get_int(c, doc["version"], "version") != 1)
    c.fail("version", "only version 1 is supported");
  const fs::path base = fs::absolute(fs::path(path)).parent_path();

  sections::SectionSet out;
  std::map<sections::Label, std::size_t> table;  // id -> index in out.labels
  const bool have_table = doc.contains("labels");
  if (have_table) {
    const json& ls = doc["labels"];
    if (!ls.is_array()) c.fail("labels", "expected an array");
    for (std::size_t i = 0; i < ls.size(); ++i) {
      const std::string f = "labels[" + std::to_string(i) + "]";
      const json& l = ls[i];
      if (!l.is_object() || !l.contains("id")) c.fail(f, "expected an object with an 'id'");
      const std::int64_t id = get_int(c, l["id"], f + ".id");
      if (id < 0 || id > std::numeric_limits<sections::Label>::max())
        c.fail(f + ".id", "label ids are integers >= 0");
      if (table.count(sections::Label(id)))
        c.fail(f + ".id", "label " + std::to_string(id) + " listed twice");
      sections::LabelInfo li;
      li.id = sections::Label(id);
      li.name = l.contains("name") ? get_string(c, l["name"], f + ".name") : "label_" + std::to_string(id);
      li.color = internal::default_color(li.id);
      if (l.contains("color")) {
        const json& col = l["color"];
        if (!col.is_array() || col.size() != 3) c.fail(f + ".color", "expected [r, g, b]");
        for (int k = 0; k < 3; ++k) {
          li.color[k] = get_number(c, col[k], f + ".color");
          if (!(li.color[k] >= 0 && li.color[k] <= 1)) c.fail(f + ".color", "components must be in [0, 1]");
        }
      }
      table[li.id] = out.labels.size();
      out.labels.push_back(li);
    }
  }
  std::optional<std::int64_t> unknown_value;
  if (doc.contains("unknown_value")) unknown_value = get_int(c, doc["unknown_value"], "unknown_value");
  if (!doc.contains("frames") || !doc["frames"].is_array() || doc["frames"].empty())
    c.fail("frames", "expected a non-empty array of frames");
  const json& frames = doc["frames"];
  std::set<std::string> ids;
  std::set<sections::Label> found;
  for (std::size_t fi = 0; fi < frames.size(); ++fi) {
    const std::string f = "frames[" + std::to_string(fi) + "]";
    const json& fr = frames[fi];
    if (!fr.is_object()) c.fail(f, "expected an object");
    char def_id[32];
    std::snprintf(def_id, sizeof def_id, "f%03zu", fi);
    const std::string id = fr.contains("id") ? get_string(c, fr["id"], f + ".id") : def_id;
    c.frame = id;
    if (id.empty()) c.fail(f + ".id", "empty frame id");
    if (!ids.insert(id).second) c.fail(f + ".id", "frame id used twice");
    if (!internal::kept_by_every(fi, opt.every, path)) continue;  // --every N: not read
    if (!fr.contains("image")) c.fail(f + ".image", "missing");
    const LabelVolume img = read_frame_image(c, base, get_string(c, fr["image"], f + ".image"), f + ".image");
    if (img.size[2] != 1)
      c.fail(f + ".image", "a 3D image (" + std::to_string(img.size[2]) + " slices) given as a frame",
             "slice label volumes with `xsect ingest VOLUME --axis`");
    LabelImage2D li;
    li.width = img.size[0];
    li.height = img.size[1];
    li.labels = img.values;
    const bool has_mask = fr.contains("mask") && !fr["mask"].is_null();
    if (has_mask || unknown_value) li.known.assign(li.labels.size(), 1);
    if (has_mask) {
      const LabelVolume m = read_frame_image(c, base, get_string(c, fr["mask"], f + ".mask"), f + ".mask");
      if (m.size != img.size)
        c.fail(f + ".mask", "mask is " + std::to_string(m.size[0]) + "x" + std::to_string(m.size[1]) +
                                "x" + std::to_string(m.size[2]) + " but the image is " +
                                std::to_string(img.size[0]) + "x" + std::to_string(img.size[1]));
      for (std::size_t i = 0; i < m.values.size(); ++i) li.known[i] = m.values[i] != 0;
    }
    for (std::size_t i = 0; i < li.labels.size(); ++i) {
      if (unknown_value && li.labels[i] == *unknown_value) li.known[i] = 0;
      if (!li.known.empty() && !li.known[i]) {
        li.labels[i] = 0;
        continue;
      }
      const sections::Label l = li.labels[i];
      const int col = int(i % std::size_t(li.width)), row = int(i / std::size_t(li.width));
      const std::string at = " at pixel (" + std::to_string(col) + ", " + std::to_string(row) + ")";
      if (l < 0) c.fail(f + ".image", "negative label " + std::to_string(l) + at);
      if (l != 0 && have_table && !table.count(l))
        c.fail(f + ".image", "label " + std::to_string(l) + at + " is not in the label table",
               "add it to 'labels' or mark it unknown with 'unknown_value'");
      if (l != 0) found.insert(l);
    }
    // Pose: image_to_world wins; otherwise the image header's geometry.
    Vector3 c0, c1;
    Point3 t;
    std::string pf = f + ".image_to_world";
    if (fr.contains("image_to_world")) {
      const json& M = fr["image_to_world"];
      double m[4][4];
      if (!M.is_array() || M.size() != 4) c.fail(pf, "expected a 4x4 matrix (4 rows of 4 numbers)");
      for (int r = 0; r < 4; ++r) {
        if (!M[r].is_array() || M[r].size() != 4) c.fail(pf, "expected a 4x4 matrix (4 rows of 4 numbers)");
        for (int k = 0; k < 4; ++k) {
          if (!M[r][k].is_number()) c.fail(pf, "non-numeric entry " + M[r][k].dump());
          m[r][k] = M[r][k].get<double>();
          if (!std::isfinite(m[r][k])) c.fail(pf, "non-finite entry");
        }
      }
      if (m[3][0] != 0 || m[3][1] != 0 || m[3][2] != 0 || m[3][3] != 1)
        c.fail(pf, "last row must be [0, 0, 0, 1]");
      c0 = {m[0][0], m[1][0], m[2][0]};
      c1 = {m[0][1], m[1][1], m[2][1]};
      t = {m[0][3], m[1][3], m[2][3]};
    } else {
      if (!img.has_header_geometry)
        c.fail(pf, "missing, and the image format holds no geometry",
               "give image_to_world, or use NIfTI/NRRD/MetaImage with origin/spacing/direction");
      c0 = img.spacing[0] * img.direction_column(0);
      c1 = img.spacing[1] * img.direction_column(1);
      t = img.origin;
      pf = f + ".image (header geometry)";
    }
    const internal::PlanePose pose =
        internal::pose_from_axes(c0, c1, t, opt.orthogonality_tolerance, path, id, pf, notes, li.height);
    if (auto sec = internal::section_from_image(li, pose, id, opt.trace, path, notes, islands))
      out.sections.push_back(std::move(*sec));
  }
  internal::finish_traced_sections(out, found, !have_table, path);
  return out;
}

}  // namespace xsect::ingest
