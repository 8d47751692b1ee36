// PLUS sequence metafiles: per-frame poses from the text header (plus_sequence.h). No ITK
// here; the pixels go through label_image_io.h.
#include "xsect/ingest/plus_sequence.h"

#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

#include <nlohmann/json.hpp>

#include "internal/pose.h"
#include "xsect/common/errors.h"
#include "xsect/ingest/label_image_io.h"

namespace xsect::ingest {
namespace {

std::string trim(const std::string& s) {
  const auto b = s.find_first_not_of(" \t\r\n");
  if (b == std::string::npos) return {};
  const auto e = s.find_last_not_of(" \t\r\n");
  return s.substr(b, e - b + 1);
}

Matrix4 parse_matrix(const std::string& text, const std::string& file, const std::string& field) {
  std::istringstream in(text);
  Matrix4 m{};
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) {
      std::string tok;
      if (!(in >> tok)) throw InputError(file, std::nullopt, field, "expected 16 numbers");
      char* end = nullptr;
      m[r][c] = std::strtod(tok.c_str(), &end);
      if (end == tok.c_str() || *end != '\0' || !std::isfinite(m[r][c]))
        throw InputError(file, std::nullopt, field, "not a finite number: '" + tok + "'");
    }
  std::string extra;
  if (in >> extra) throw InputError(file, std::nullopt, field, "more than 16 numbers");
  if (m[3][0] != 0 || m[3][1] != 0 || m[3][2] != 0 || m[3][3] != 1)
    throw InputError(file, std::nullopt, field, "last row must be 0 0 0 1");
  return m;
}

Matrix4 mul(const Matrix4& a, const Matrix4& b) {
  Matrix4 c{};
  for (int r = 0; r < 4; ++r)
    for (int k = 0; k < 4; ++k) {
      double s = 0;
      for (int j = 0; j < 4; ++j) s += a[r][j] * b[j][k];
      c[r][k] = s;
    }
  return c;
}

/// Inverse of an affine 4x4 (last row 0 0 0 1); false if the 3x3 part is singular.
bool invert_affine(const Matrix4& m, Matrix4& out) {
  const double a = m[0][0], b = m[0][1], c = m[0][2], d = m[1][0], e = m[1][1], f = m[1][2],
               g = m[2][0], h = m[2][1], i = m[2][2];
  const double A = e * i - f * h, B = -(d * i - f * g), C = d * h - e * g;
  const double det = a * A + b * B + c * C;
  const double scale = std::fabs(a) + std::fabs(b) + std::fabs(c) + std::fabs(d) + std::fabs(e) +
                       std::fabs(f) + std::fabs(g) + std::fabs(h) + std::fabs(i);
  if (!(std::fabs(det) > 1e-12 * scale * scale * scale)) return false;
  const double inv[3][3] = {{A / det, -(b * i - c * h) / det, (b * f - c * e) / det},
                            {B / det, (a * i - c * g) / det, -(a * f - c * d) / det},
                            {C / det, -(a * h - b * g) / det, (a * e - b * d) / det}};
  out = Matrix4{};
  for (int r = 0; r < 3; ++r) {
    double t = 0;
    for (int k = 0; k < 3; ++k) out[r][k] = inv[r][k], t += inv[r][k] * m[k][3];
    out[r][3] = -t;
  }
  out[3][3] = 1;
  return true;
}

}  // namespace

PlusConfig read_plus_config(const std::string& path) {
  using nlohmann::json;
  std::ifstream in(path);
  if (!in) throw InputError(path, std::nullopt, "", "cannot open the PLUS config");
  json doc;
  try {
    doc = json::parse(in);
  } catch (const json::exception& e) {
    throw InputError(path, std::nullopt, "", std::string("not valid JSON: ") + e.what());
  }
  if (!doc.is_object() || doc.value("format", "") != "xsect-plus-config")
    throw InputError(path, std::nullopt, "format", "expected \"xsect-plus-config\"");
  if (!doc.contains("version") || doc["version"] != 1)
    throw InputError(path, std::nullopt, "version", "only version 1 is supported");
  PlusConfig c;
  const json& m = doc.value("image_to_probe", json());
  std::string flat;
  if (!m.is_array() || m.size() != 4) throw InputError(path, std::nullopt, "image_to_probe", "expected a 4x4 matrix");
  for (const json& row : m) {
    if (!row.is_array() || row.size() != 4) throw InputError(path, std::nullopt, "image_to_probe", "expected a 4x4 matrix");
    for (const json& x : row) {
      if (!x.is_number()) throw InputError(path, std::nullopt, "image_to_probe", "non-numeric entry " + x.dump());
      char b[40];
      std::snprintf(b, sizeof b, "%.17g ", x.get<double>());
      flat += b;
    }
  }
  c.image_to_probe = parse_matrix(flat, path, "image_to_probe");
  for (auto [key, dst] : {std::pair<const char*, std::string*>{"probe", &c.probe},
                          {"reference", &c.reference}, {"tracker", &c.tracker}})
    if (doc.contains(key)) {
      if (!doc[key].is_string() || doc[key].get<std::string>().empty())
        throw InputError(path, std::nullopt, key, "expected a non-empty string");
      *dst = doc[key].get<std::string>();
    }
  return c;
}

PlusSequencePoses read_plus_sequence_poses(const std::string& path, const PlusConfig& cfg,
                                           sections::ReadNotes* notes) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path, std::nullopt, "", "cannot open the sequence file");
  std::map<std::string, std::string> head;
  std::map<int, std::map<std::string, std::string>> frames;
  std::string line;
  std::size_t bytes = 0;
  bool data_line = false;
  while (std::getline(in, line)) {
    bytes += line.size() + 1;
    if (bytes > (std::size_t(64) << 20))
      throw InputError(path, std::nullopt, "", "header longer than 64 MB; not a sequence metafile");
    const auto eq = line.find('=');
    if (eq == std::string::npos) continue;
    const std::string key = trim(line.substr(0, eq)), val = trim(line.substr(eq + 1));
    int n = -1;
    int consumed = 0;
    if (key.rfind("Seq_Frame", 0) == 0 && std::sscanf(key.c_str(), "Seq_Frame%d_%n", &n, &consumed) == 1 &&
        consumed > 0) {
      frames[n][key.substr(std::size_t(consumed))] = val;
    } else {
      head[key] = val;
    }
    if (key == "ElementDataFile") {
      data_line = true;
      break;
    }
  }
  if (!data_line || head["ObjectType"] != "Image")
    throw InputError(path, std::nullopt, "", "not a MetaImage sequence file (no ObjectType/ElementDataFile)");
  PlusSequencePoses out;
  {
    std::istringstream ds(head["DimSize"]);
    if (!(ds >> out.size[0] >> out.size[1] >> out.size[2]))
      throw InputError(path, std::nullopt, "DimSize", "expected 3 sizes (columns rows frames)");
  }
  const std::string orient = head.count("UltrasoundImageOrientation") ? head["UltrasoundImageOrientation"] : "MF";
  // A poses-only sequence (DimSize 0 0 N, orientation "XX": a tracking recording) has no
  // pixels to be mis-oriented; the calibration then defines the MF image it would hold.
  const bool has_pixels = out.size[0] > 0 && out.size[1] > 0;
  if (has_pixels && orient != "MF" && orient != "MFA")
    throw InputError(path, std::nullopt, "UltrasoundImageOrientation",
                     "images stored '" + orient + "'; only MF/MFA are supported",
                     "re-save the sequence in MF orientation with PLUS");
  const std::string p2t = cfg.probe + "To" + cfg.tracker + "Transform";
  const std::string r2t = cfg.reference + "To" + cfg.tracker + "Transform";
  const std::string i2r = "ImageTo" + cfg.reference + "Transform";
  std::size_t skipped = 0;
  for (auto& [n, f] : frames) {
    if (n < 0 || n >= out.size[2]) continue;
    char fb[32];
    std::snprintf(fb, sizeof fb, "Seq_Frame%04d_", n);
    const std::string pre = fb;
    auto usable = [&](const std::string& name, std::string* why) {
      auto it = f.find(name);
      if (it == f.end()) return *why = name + " missing", false;
      auto st = f.find(name + "Status");
      if (st != f.end() && st->second != "OK") return *why = name + "Status = " + st->second, false;
      return true;
    };
    PlusFrame pf;
    pf.index = n;
    std::string why;
    if (usable(i2r, &why)) {
      pf.image_to_reference = parse_matrix(f[i2r], path, pre + i2r);
    } else {
      std::string why2;
      if (!usable(p2t, &why) || !usable(r2t, &why2)) {
        ++skipped;
        if (notes)
          notes->messages.push_back(path + ": frame " + std::to_string(n) + " skipped: " +
                                    (why2.empty() ? why : why + ", " + why2));
        continue;
      }
      const Matrix4 P = parse_matrix(f[p2t], path, pre + p2t);
      const Matrix4 R = parse_matrix(f[r2t], path, pre + r2t);
      Matrix4 Rinv;
      if (!invert_affine(R, Rinv)) throw InputError(path, std::nullopt, pre + r2t, "singular transform");
      pf.image_to_reference = mul(Rinv, mul(P, cfg.image_to_probe));
    }
    out.frames.push_back(pf);
  }
  if (out.frames.empty())
    throw InputError(path, std::nullopt, "", "no frame with a usable pose (" + std::to_string(skipped) +
                                                 " skipped)", "check the transform names in the PLUS config");
  return out;
}

sections::SectionSet sections_from_plus_sequence(const std::string& path, const std::string& config_path,
                                                 const IngestOptions& opt, sections::ReadNotes* notes,
                                                 std::vector<MergedIsland>* islands) {
  const PlusConfig cfg = read_plus_config(config_path);
  const PlusSequencePoses poses = read_plus_sequence_poses(path, cfg, notes);
  if (poses.size[0] < 1 || poses.size[1] < 1)  // ITK would say "Unknown component type"
    throw InputError(path, std::nullopt, "DimSize",
                     "the sequence holds poses but no images (DimSize " + std::to_string(poses.size[0]) + " " +
                         std::to_string(poses.size[1]) + " " + std::to_string(poses.size[2]) + "): nothing to trace",
                     "simulate frames along its poses: xsect slice MESHES --planes tracked:SEQ --plus-config CFG --size WxH");
  const LabelVolume vol = read_label_volume(path);
  if (vol.size[0] != poses.size[0] || vol.size[1] != poses.size[1] || vol.size[2] != poses.size[2])
    throw InputError(path, std::nullopt, "DimSize", "header and pixel data disagree on the size");
  sections::SectionSet out;
  std::set<sections::Label> found;
  for (std::size_t fi = 0; fi < poses.frames.size(); ++fi) {
    if (!internal::kept_by_every(fi, opt.every, path)) continue;  // --every N
    const PlusFrame& f = poses.frames[fi];
    char id[32];
    std::snprintf(id, sizeof id, "frame%04d", f.index);
    LabelImage2D li;
    li.width = vol.size[0];
    li.height = vol.size[1];
    li.labels.resize(std::size_t(li.width) * li.height);
    if (opt.unknown_value) li.known.assign(li.labels.size(), 1);
    for (int r = 0; r < li.height; ++r)
      for (int c = 0; c < li.width; ++c) {
        const std::size_t i = std::size_t(r) * li.width + c;
        const std::int32_t x = vol.at(c, r, f.index);
        if (opt.unknown_value && x == *opt.unknown_value) {
          li.known[i] = 0;
          continue;
        }
        if (x < 0) throw InputError(path, std::string(id), "image", "negative label " + std::to_string(x));
        li.labels[i] = x;
        if (x) found.insert(x);
      }
    const Matrix4& M = f.image_to_reference;
    const internal::PlanePose pose = internal::pose_from_axes(
        {M[0][0], M[1][0], M[2][0]}, {M[0][1], M[1][1], M[2][1]}, {M[0][3], M[1][3], M[2][3]},
        opt.orthogonality_tolerance, path, std::string(id), "ImageToReference", notes, li.height);
    if (auto sec = internal::section_from_image(li, pose, id, opt.trace, path, notes, islands))
      out.sections.push_back(std::move(*sec));
  }
  internal::finish_traced_sections(out, found, true, path);
  return out;
}

}  // namespace xsect::ingest
