#pragma once
/// xsect::ingest PLUS / Slicer sequence metafiles (`.igs.mha`, `.seq.mha`): tracked 2D frames
/// stacked as a 3D MetaImage, with per-frame fields `Seq_FrameNNNN_<From>To<To>Transform`
/// (16 numbers, row-major 4x4) and `..TransformStatus` (OK / INVALID). Poses only here;
/// the pixels are read through label_image_io.h. See docs/ingest.md.
#include <array>
#include <string>
#include <vector>

#include "xsect/ingest/ingest.h"
#include "xsect/sections/io.h"

namespace xsect::ingest {

using Matrix4 = std::array<std::array<double, 4>, 4>;

/// Calibration and frame names (a small JSON file, docs/ingest.md "PLUS sequences"):
///   {"format": "xsect-plus-config", "version": 1,
///    "image_to_probe": [[..4..], [..], [..], [0, 0, 0, 1]],
///    "probe": "Probe", "reference": "Reference", "tracker": "Tracker"}
/// image_to_probe is PLUS's ImageToProbe calibration (pixel -> probe mm, for MF images).
struct PlusConfig {
  Matrix4 image_to_probe{};
  std::string probe = "Probe", reference = "Reference", tracker = "Tracker";
};

struct PlusFrame {
  int index = 0;               ///< frame number NNNN in the file
  Matrix4 image_to_reference;  ///< pixel (col, row, 0, 1) -> reference mm
};

struct PlusSequencePoses {
  std::array<int, 3> size{0, 0, 0};  ///< columns, rows, frames (DimSize)
  std::vector<PlusFrame> frames;     ///< frames with valid transforms, in file order
};

/// Reads a PlusConfig JSON. Throws InputError naming the file and field.
PlusConfig read_plus_config(const std::string& path);

/// Reads the header of a sequence metafile (not the pixels) and composes, per frame,
///   ImageToReference = inv(ReferenceToTracker) · ProbeToTracker · ImageToProbe
/// or takes `Seq_FrameNNNN_ImageToReferenceTransform` when the file has it. Frames whose
/// needed transforms are missing or not "OK" are skipped, each with a note. Only images
/// stored MF (UltrasoundImageOrientation MF/MFA, or absent) are accepted: the calibration
/// is defined for them. Throws InputError (file, "Seq_FrameNNNN_..." field) on a malformed
/// matrix, a singular ReferenceToTracker, or no usable frame. Cost: one pass over the header.
PlusSequencePoses read_plus_sequence_poses(const std::string& path, const PlusConfig& cfg,
                                           sections::ReadNotes* notes = nullptr);

/// A sequence whose pixels are labels (a segmented sweep) -> one section per valid frame
/// (id "frame0007"), placed with its ImageToReference like a frames manifest entry; pixels
/// equal to opt.unknown_value are unknown. Labels are named "label_<id>".
sections::SectionSet sections_from_plus_sequence(const std::string& path,
                                                 const std::string& config_path,
                                                 const IngestOptions& opt = {},
                                                 sections::ReadNotes* notes = nullptr,
                                                 std::vector<MergedIsland>* islands = nullptr);

}  // namespace xsect::ingest
