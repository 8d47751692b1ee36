// xsect slice: writing label frames, masks and the frames manifest (docs/frames-json.md).
// Images through label_image_io.h (ITK stays in label_image_io.cpp).
#include <filesystem>
#include <fstream>
#include <iomanip>

#include <nlohmann/json.hpp>

#include "xsect/common/errors.h"
#include "xsect/ingest/slice.h"

namespace xsect::ingest {

SliceWriteResult write_frames(const std::vector<FramePose>& frames, const std::vector<LabelImage2D>& images,
                              const std::vector<sections::LabelInfo>& labels, const std::string& dir,
                              const std::string& ext, sections::ReadNotes* notes) {
  namespace fs = std::filesystem;
  using nlohmann::json;
  if (frames.size() != images.size())
    throw InternalError("write_frames: frames and images differ in number");
  if (ext != "png" && ext != "nrrd")
    throw InputError("", std::nullopt, "--format", "unknown image format '" + ext + "'", "use png or nrrd");
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) throw InputError(dir, std::nullopt, "-o", "cannot create the directory: " + ec.message());

  SliceWriteResult res;
  json jf = json::array();
  for (std::size_t k = 0; k < frames.size(); ++k) {
    const FramePose& f = frames[k];
    const LabelImage2D& im = images[k];
    std::size_t known = 0, labelled = 0;
    for (std::size_t i = 0; i < im.labels.size(); ++i)
      if (im.known.empty() || im.known[i]) {
        ++known;
        if (im.labels[i] != 0) ++labelled;
      }
    if (known == 0) {
      ++res.frames_skipped;
      if (notes) notes->messages.push_back("frame '" + f.id + "' has no pixel inside the source: not written");
      continue;
    }
    res.known_pixels += known, res.labelled_pixels += labelled;
    LabelVolume v;
    v.size = {im.width, im.height, 1};
    v.values = im.labels;
    const double su = norm(f.col_step), sv = norm(f.row_step);
    const Vector3 n = cross((1 / su) * f.col_step, (1 / sv) * f.row_step);
    v.has_header_geometry = ext != "png";
    if (v.has_header_geometry) {  // NRRD: header geometry = the pose (the manifest's wins anyway)
      v.origin = f.origin;
      v.spacing = {su, sv, 1};
      v.direction = {{{f.col_step.x / su, f.row_step.x / sv, n.x},
                      {f.col_step.y / su, f.row_step.y / sv, n.y},
                      {f.col_step.z / su, f.row_step.z / sv, n.z}}};
    }  // PNG has no geometry: identity header, the pose is in the manifest only
    const std::string image = f.id + "." + ext;
    write_label_volume(v, (fs::path(dir) / image).string());
    json e = {{"id", f.id}, {"image", image}};
    if (known != im.labels.size()) {
      LabelVolume m = v;
      for (std::size_t i = 0; i < m.values.size(); ++i) m.values[i] = im.known[i] ? 255 : 0;
      const std::string mask = f.id + "_mask.png";
      write_label_volume(m, (fs::path(dir) / mask).string());
      e["mask"] = mask;
    }
    e["image_to_world"] = {{f.col_step.x, f.row_step.x, n.x, f.origin.x},
                           {f.col_step.y, f.row_step.y, n.y, f.origin.y},
                           {f.col_step.z, f.row_step.z, n.z, f.origin.z},
                           {0, 0, 0, 1}};
    jf.push_back(e);
    ++res.frames_written;
  }
  if (res.frames_written == 0)
    throw InputError(dir, std::nullopt, "frames", "no frame has a pixel inside the source",
                     "check --size / --spacing and the plane family");
  json jl = json::array();
  for (const auto& l : labels) jl.push_back({{"id", l.id}, {"name", l.name}, {"color", l.color}});
  json doc = {{"format", "xsect-frames"}, {"version", 1}, {"labels", jl}, {"frames", jf}};
  res.manifest = (fs::path(dir) / "frames.frames.json").string();
  std::ofstream os(res.manifest);
  os << std::setprecision(17) << doc.dump(1) << "\n";
  if (!os) throw InputError(res.manifest, std::nullopt, "-o", "cannot write the manifest");
  return res;
}

}  // namespace xsect::ingest
