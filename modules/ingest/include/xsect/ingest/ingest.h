#pragma once
/// xsect::ingest — label images with poses and label volumes -> sections (DESIGN.md §4).
/// The entry points of `xsect ingest`. Readers throw xsect::InputError naming the file,
/// the frame (as section id) and the field; every repair or dropped island is a note.
/// The result is not yet validated: call sections::validate_sections on it (the CLI does).
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "xsect/ingest/trace_label_image.h"
#include "xsect/sections/io.h"
#include "xsect/sections/section_set.h"

namespace xsect::ingest {

struct IngestOptions {
  TraceOptions trace;  ///< --simplify PX, --min-island PX
  /// Pose repair: |cos| of the angle between the two in-plane axes (image_to_world columns
  /// 0 and 1, or a header's direction columns) up to this is repaired by Gram–Schmidt (v is
  /// made orthogonal to u) and noted; beyond it: InputError. 1e-4 (0.006°) absorbs float
  /// round-off of NIfTI headers (~1e-8) and 4-decimal pose files, not real shear.
  double orthogonality_tolerance = 1e-4;

  /// --every N: keep the 1st, (N+1)th, (2N+1)th, ... of the chosen volume slices, of a
  /// manifest's frames (in manifest order; frames not kept are not read) or of a PLUS
  /// sequence's valid tracked frames. 0 or 1 = all; negative: InputError.
  int every = 0;

  // Label volumes only.
  char axis = 'k';           ///< --axis i|j|k: slices are planes of constant index on this axis
  std::vector<int> slices;   ///< --slices 10,20,30 (explicit); empty = auto (slices with a label)
  std::optional<std::int32_t> unknown_value;  ///< --unknown-value V: voxels with V are unknown
};

/// Reads a frames manifest (`*.frames.json`, docs/frames-json.md): one 2D label image per
/// frame with an image-to-world pose, optional mask and unknown value, and the label table.
/// One section per frame, id = frame id, origin = world position of pixel (0, 0), u/v = the
/// normalised pixel axes (columns 0 and 1 of image_to_world), known region = traced mask.
/// Throws InputError naming the manifest, the frame and the field: missing or unreadable
/// image or mask, mask size mismatch, 3D image as a frame, bad pose (non-finite, last row
/// not 0 0 0 1, zero or parallel axes, non-orthogonal beyond the tolerance), labels not in
/// the table, duplicate frame ids. Cost: one trace per frame (trace_label_image.h).
sections::SectionSet sections_from_frames(const std::string& manifest_path,
                                          const IngestOptions& opt = {},
                                          sections::ReadNotes* notes = nullptr,
                                          std::vector<MergedIsland>* islands = nullptr);

/// Slices a 3D label volume (NIfTI, NRRD, MetaImage) along opt.axis: each chosen slice is
/// a full section through the voxel centres of index `s` on that axis, placed with the
/// volume's origin, spacing and direction cosines exactly where ITK puts those voxels
/// (TransformIndexToPhysicalPoint). Axis i -> (u, v) along (j, k); j -> (i, k); k -> (i, j).
/// Section ids: axis letter + index ("k042"). Labels: every non-zero value found in the
/// chosen slices, named "label_<id>". Throws InputError: unreadable file, not 3D, slice out
/// of range, no slice with labels, direction not orthonormal beyond the tolerance.
sections::SectionSet sections_from_label_volume(const std::string& path,
                                                const IngestOptions& opt = {},
                                                sections::ReadNotes* notes = nullptr,
                                                std::vector<MergedIsland>* islands = nullptr);

/// Islands merged by --min-island: every reader above takes an optional `islands` list.
/// Given, each merged island is appended there (with its section id) instead of becoming
/// one note each (the default), so a caller can summarise thousands of them.
///
/// Summary of merged islands for stderr: total count, pixels and area; per label the
/// count, pixels, area and number of sections; the sections with the most islands; and
/// the `largest` biggest islands, each described in full. "" when `islands` is empty.
std::string summarize_islands(const std::vector<MergedIsland>& islands, std::size_t largest = 5);

/// True if `path` names a label volume by its extension (.nii, .nii.gz, .nrrd, .nhdr,
/// .mha, .mhd, .inr, .inr.gz); false for a frames manifest (.json). The CLI dispatches on this.
bool is_label_volume_path(const std::string& path);

}  // namespace xsect::ingest
