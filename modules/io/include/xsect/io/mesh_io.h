#pragma once
/// xsect::io — reading and writing the output meshes. VTK lives in src/ only.
///  - interfaces.vtp: VTK XML PolyData, triangles with int cell arrays `label_front`,
///    `label_back` (and `owner` when known).
///  - label_<id>.<stl|ply|obj|vtp>: one closed surface per label.
/// Errors reading: xsect::InputError naming the file. Coordinates are world LPS mm.
#include <string>
#include <vector>

#include "xsect/meshing/interface_mesh.h"
#include "xsect/meshing/polygon_soup.h"
#include "xsect/sections/section_set.h"

namespace xsect::io {

enum class MeshFormat { stl, ply, obj, vtp };

/// "stl,ply" -> {stl, ply}. Throws InputError on an unknown name or an empty list.
std::vector<MeshFormat> parse_mesh_formats(const std::string& csv);
std::string extension(MeshFormat f);  ///< "stl", ...

void write_interface_vtp(const meshing::InterfaceMesh& m, const std::string& path);
meshing::InterfaceMesh read_interface_vtp(const std::string& path);

/// A polygon soup (e.g. a reconstruction stage, core::StageDump) as VTK XML PolyData:
/// Float64 points, polygons, one Int32 cell array per soup cell array, one Float64 point
/// array per soup point array (docs/output.md). Throws InputError naming the file.
void write_polygon_soup_vtp(const meshing::PolygonSoup& s, const std::string& path);
/// Reads any .vtp of polygons (no vertex, line or strip cells): every integer-valued
/// one-component cell array becomes a soup cell array, every one-component point array a
/// point array. Throws InputError naming the file (not VTP, non-polygon cells, bad indices).
meshing::PolygonSoup read_polygon_soup_vtp(const std::string& path);

/// Writes one label surface; `color` (RGB in [0,1]) is stored where the format allows (PLY,
/// VTP). STL is binary.
void write_label_surface(const meshing::LabelSurface& s, MeshFormat f, const std::string& path,
                         const std::array<double, 3>& color = {0.5, 0.5, 0.5});
/// Reads a surface by extension (.stl, .ply, .obj, .vtp, and .off read only); `label` set by
/// the caller.
meshing::LabelSurface read_label_surface(const std::string& path);

/// True if `read_label_surface` reads `path` by its extension (any case).
bool is_surface_path(const std::string& path);

/// Writes OUTDIR/interfaces.vtp and OUTDIR/label_<id>.<ext> for every label != 0 in the
/// mesh and every format; creates OUTDIR. Returns the paths written. Colours from `labels`.
std::vector<std::string> write_output_meshes(const meshing::InterfaceMesh& m,
                                             const std::string& outdir,
                                             const std::vector<MeshFormat>& formats,
                                             const std::vector<sections::LabelInfo>& labels);

}  // namespace xsect::io
