// xsect::io dispatch: format names, reading by extension, the output folder layout.
#include "xsect/io/mesh_io.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <filesystem>
#include <regex>
#include <set>
#include <system_error>

#include "mesh_formats.h"

namespace xsect::io {

namespace fs = std::filesystem;
using namespace detail;

namespace {

std::string lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return s;
}

std::string trim(const std::string& s) {
  const auto b = s.find_first_not_of(" \t");
  if (b == std::string::npos) return {};
  const auto e = s.find_last_not_of(" \t");
  return s.substr(b, e - b + 1);
}

}  // namespace

std::vector<MeshFormat> parse_mesh_formats(const std::string& csv) {
  std::vector<MeshFormat> out;
  std::size_t start = 0;
  while (start <= csv.size()) {
    const std::size_t comma = std::min(csv.find(',', start), csv.size());
    const std::string name = lower(trim(csv.substr(start, comma - start)));
    start = comma + 1;
    if (name.empty()) continue;
    MeshFormat f;
    if (name == "stl") f = MeshFormat::stl;
    else if (name == "ply") f = MeshFormat::ply;
    else if (name == "obj") f = MeshFormat::obj;
    else if (name == "vtp") f = MeshFormat::vtp;
    else
      throw InputError("", std::nullopt, "formats", "unknown mesh format '" + name + "'",
                       "use a comma-separated list of stl, ply, obj, vtp");
    if (std::find(out.begin(), out.end(), f) == out.end()) out.push_back(f);
  }
  if (out.empty())
    throw InputError("", std::nullopt, "formats", "no mesh format given",
                     "use a comma-separated list of stl, ply, obj, vtp");
  return out;
}

std::string extension(MeshFormat f) {
  switch (f) {
    case MeshFormat::stl: return "stl";
    case MeshFormat::ply: return "ply";
    case MeshFormat::obj: return "obj";
    case MeshFormat::vtp: return "vtp";
  }
  XSECT_CHECK(false, "unknown MeshFormat");
}

void detail::check_surface(const LabelSurface& s, const std::string& path) {
  for (std::size_t i = 0; i < s.vertices.size(); ++i) {
    const Point3& p = s.vertices[i];
    if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z))
      fail(path, "points[" + std::to_string(i) + "]", "non-finite coordinate");
  }
  const auto n = static_cast<std::int64_t>(s.vertices.size());
  for (std::size_t t = 0; t < s.triangles.size(); ++t)
    for (std::int32_t v : s.triangles[t])
      if (v < 0 || v >= n)
        fail(path, "triangles[" + std::to_string(t) + "]",
             "vertex index " + std::to_string(v) + " out of range (" + std::to_string(n) +
                 " vertices)");
}

void write_label_surface(const meshing::LabelSurface& s, MeshFormat f, const std::string& path,
                         const std::array<double, 3>& color) {
  switch (f) {
    case MeshFormat::stl: write_stl(s, path); return;
    case MeshFormat::ply: write_ply(s, path, color); return;
    case MeshFormat::obj: write_obj(s, path); return;
    case MeshFormat::vtp: write_surface_vtp(s, path, color); return;
  }
  XSECT_CHECK(false, "unknown MeshFormat");
}

bool is_surface_path(const std::string& path) {
  const std::string ext = lower(fs::path(path).extension().string());
  return ext == ".stl" || ext == ".ply" || ext == ".obj" || ext == ".vtp" || ext == ".off";
}

meshing::LabelSurface read_label_surface(const std::string& path) {
  const std::string ext = lower(fs::path(path).extension().string());
  std::error_code ec;
  if (!fs::is_regular_file(path, ec)) fail(path, "", "no such file");
  if (ext == ".stl") return read_stl(path);
  if (ext == ".ply") return read_ply(path);
  if (ext == ".obj") return read_obj(path);
  if (ext == ".vtp") return read_surface_vtp(path);
  if (ext == ".off") return read_off(path);
  fail(path, "", "unknown surface file extension '" + ext + "'",
       "expected .stl, .ply, .obj, .vtp or .off");
}

std::vector<std::string> write_output_meshes(const meshing::InterfaceMesh& m,
                                             const std::string& outdir,
                                             const std::vector<MeshFormat>& formats,
                                             const std::vector<sections::LabelInfo>& labels) {
  std::error_code ec;
  fs::create_directories(outdir, ec);
  if (ec || !fs::is_directory(outdir))
    fail(outdir, "", "cannot create output folder" + (ec ? ": " + ec.message() : std::string()));

  const std::vector<meshing::Label> present = meshing::labels_in(m);
  std::set<std::string> written_names;
  std::vector<std::string> written;
  const std::string ipath = (fs::path(outdir) / "interfaces.vtp").string();
  write_interface_vtp(m, ipath);
  written.push_back(ipath);
  for (meshing::Label l : present) {
    const meshing::LabelSurface s = meshing::extract_label_surface(m, l);
    std::array<double, 3> rgb{0.5, 0.5, 0.5};
    for (const auto& info : labels)
      if (info.id == l) rgb = info.color;
    for (MeshFormat f : formats) {
      const std::string name = "label_" + std::to_string(l) + "." + extension(f);
      const std::string p = (fs::path(outdir) / name).string();
      write_label_surface(s, f, p, rgb);
      written_names.insert(name);
      written.push_back(p);
    }
  }
  // A label file left by an earlier run into the same folder would describe another
  // mesh (and fail `xsect validate`): remove label_<id>.<ext> files we did not write.
  static const std::regex ours(R"(label_-?[0-9]+\.(stl|ply|obj|vtp))");
  for (const auto& e : fs::directory_iterator(outdir, ec)) {
    const std::string name = e.path().filename().string();
    if (e.is_regular_file() && std::regex_match(name, ours) && !written_names.count(name))
      fs::remove(e.path(), ec);
  }
  return written;
}

}  // namespace xsect::io
