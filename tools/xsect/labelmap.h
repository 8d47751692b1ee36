#pragma once
// Shared by `xsect rasterize` and `xsect reconstruct --labelmap`: the reconstruction as a
// label volume on the grid of a reference image (3D Slicer users load it as a segmentation).
#include <string>

#include "xsect/meshing/interface_mesh.h"

namespace xsect::cli {

/// Reads the 3D reference volume `reference` (NIfTI, NRRD, MetaImage; its grid only),
/// rasterises `m` on that grid (eval::rasterize_labels) and writes the label volume to
/// `output` (format by extension). Prints a summary unless --quiet; notes an invalid
/// partition. Throws InputError naming the reference if it is not a 3D volume with geometry.
void write_labelmap_on_reference(const meshing::InterfaceMesh& m, const std::string& reference,
                                 const std::string& output);

}  // namespace xsect::cli
