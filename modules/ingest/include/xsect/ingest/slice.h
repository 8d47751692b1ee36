#pragma once
/// xsect::ingest slice — simulates a scanning protocol on a known object (`xsect slice`,
/// docs/slice.md): plans frame poses (parallel, orthogonal, oblique, fan, tracked), samples
/// a label volume or a set of closed labelled meshes at every frame pixel centre, and writes
/// label images, masks and a frames manifest (docs/frames-json.md) that
/// `xsect ingest` reads. Plain types only (no ITK, no CGAL here); the volume is sampled
/// through label_image_io.h, meshes are passed in as triangle soups (the CLI reads them
/// with xsect::io).
#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "xsect/common/geometry.h"
#include "xsect/ingest/label_image_io.h"
#include "xsect/ingest/trace_label_image.h"
#include "xsect/sections/io.h"

namespace xsect::ingest {

/// A frame: pixel (col, row) centre at origin + col*col_step + row*row_step (world mm),
/// i.e. image_to_world = [col_step | row_step | normal | origin]. col_step ⟂ row_step.
struct FramePose {
  std::string id;
  int width = 0, height = 0;
  Point3 origin;
  Vector3 col_step, row_step;
  /// Fan frames only: pixels are known iff inside the fan (apex in pixel coordinates, the
  /// central direction, half-angle and radial range in pixels). Empty = all pixels known.
  struct Fan {
    Point2 apex_px;
    Point2 dir{0, 1};
    double half_angle_rad = 0, r_min_px = 0, r_max_px = 0;
  };
  std::optional<Fan> fan;

  Point3 pixel_to_world(double col, double row) const { return origin + col * col_step + row * row_step; }
};

enum class PlaneFamily { parallel, orthogonal, oblique, fan, tracked };

/// "parallel" | "orthogonal" | "oblique" | "fan" | "tracked:FILE" -> family (and FILE).
/// Throws InputError (field "--planes") on anything else.
PlaneFamily parse_plane_family(const std::string& s, std::string* tracked_file = nullptr);

struct SliceOptions {
  PlaneFamily family = PlaneFamily::parallel;
  int count = 10;            ///< --count: planes (parallel, oblique) or fan frames; >= 1
  char axis = 'z';           ///< --axis x|y|z: stack / sweep axis (world LPS)
  std::uint64_t seed = 1;    ///< --seed: oblique planes (mt19937_64, own uniform mapping)
  double spacing_mm = 0;     ///< --spacing: pixel spacing; 0 = default (see plan_frames)
  int width = 0, height = 0; ///< --size WxH: 0 = cover the object's cross-section
  double fan_half_angle_deg = 30;  ///< fan: half opening angle of each frame's fan
  double fan_sweep_deg = 60;       ///< fan: total tilt range of the sweep
  std::string tracked_sequence;    ///< tracked: PLUS sequence (.igs.mha) with the poses
  std::string plus_config;         ///< tracked: calibration JSON (plus_sequence.h)
};

/// Plans the frames for `bounds` (the object's world box). Spacing: opt.spacing_mm, else
/// `default_spacing`. Frame size: opt.width x opt.height, else the fewest square pixels of
/// side h covering the projection of the box onto the plane; either way centred on that
/// projection (a volume sliced at its own spacing along an index axis gets pixel centres
/// on voxel centres).
///  - parallel: opt.count planes normal to opt.axis at the centres of count equal slabs;
///    pixel axes (columns, rows): z -> (x, y), x -> (y, z), y -> (x, z).
///  - orthogonal: three planes through the box centre, normals x, y, z (same axes).
///  - oblique: opt.count planes, uniformly random normals, offset from the centre by up to
///    1/4 of the box's extent along the normal; reproducible from opt.seed.
///  - fan: a probe at 5% of the diagonal below the box (along -axis) tilts through
///    opt.fan_sweep_deg about the next world axis; each frame is known only in its fan
///    (apex excluded up to the probe distance, so fans never meet).
///  - tracked: the valid frames of opt.tracked_sequence with opt.plus_config (image to
///    reference = image_to_world; spacing from the calibration); size from --size or the
///    sequence's DimSize; --spacing is refused (the calibration fixes it). --count is
///    used by parallel, oblique and fan only.
/// Throws InputError: count < 1, empty box, spacing <= 0, no tracked frame, size missing.
/// Cost: O(frames).
std::vector<FramePose> plan_frames(const Box3& bounds, double default_spacing, const SliceOptions& opt,
                                   sections::ReadNotes* notes = nullptr);

/// World box of the volume (voxel centres ± half a voxel, through the direction matrix)
/// and the volume's smallest spacing.
Box3 volume_bounds(const LabelVolume& vol);
double volume_min_spacing(const LabelVolume& vol);

/// Nearest-neighbour sample of `vol` at each pixel centre of `f` (world -> continuous
/// index through the inverse of direction·diag(spacing), rounded half away from zero).
/// Pixels outside the volume, or outside the fan, are unknown (known = 0); values < 0
/// are refused (InputError on `source_name`). Cost: O(width·height).
LabelImage2D sample_volume(const LabelVolume& vol, const FramePose& f, const std::string& source_name);

/// A closed, consistently oriented or not, triangle mesh carrying one label.
struct LabelledMesh {
  std::int32_t label = 1;
  std::string name;
  std::vector<Point3> vertices;
  std::vector<std::array<int, 3>> triangles;
};

/// Throws InputError naming m.name unless every undirected edge of `m` is used an even
/// number of times (closed) and every vertex index is in range. O(T log T).
void check_closed_mesh(const LabelledMesh& m);

/// World box of the meshes' vertices. Throws InputError if there is no vertex.
Box3 meshes_bounds(const std::vector<LabelledMesh>& meshes);

/// Label of each pixel centre of `f` = label of the *last* mesh (in the given order) that
/// contains it, 0 if none; every pixel is known unless outside the fan. Containment:
/// parity of the crossings of the frame row (a line through the pixel centres) with the
/// mesh triangles right of the pixel, by a watertight test: the side of the line with
/// respect to each edge is evaluated once per undirected edge (canonical vertex order) and
/// a zero is broken by simulation of simplicity (the row shifted by eps·row_step +
/// eps²·normal), so a row through an edge or a vertex crosses each sheet exactly once.
/// Doubles, no epsilon: exact when the Plücker products are (e.g. small dyadic
/// coordinates); otherwise a pixel centre within rounding of the surface may fall on either
/// side. Limitation: a row containing a mesh edge is not disambiguated. Meshes must be
/// closed (each edge used an even
/// number of times): else InputError naming the mesh and an open edge.
/// Cost: O(T + H·k + W·H) per frame, k = triangles crossing a row.
LabelImage2D sample_meshes(const std::vector<LabelledMesh>& meshes, const FramePose& f);

/// Output of write_frames.
struct SliceWriteResult {
  std::string manifest;           ///< DIR/frames.frames.json
  std::size_t frames_written = 0; ///< frames with at least one known pixel
  std::size_t frames_skipped = 0; ///< frames without a known pixel (not written, noted)
  std::size_t known_pixels = 0, labelled_pixels = 0;
};

/// Writes DIR/<id>.<ext> (labels; ext "png" 8/16-bit or "nrrd"), DIR/<id>_mask.png (255 =
/// known) when some pixel is unknown, and DIR/frames.frames.json (docs/frames-json.md:
/// image_to_world, label table `labels`). Creates DIR. Throws InputError if it cannot write
/// or a label does not fit the format (PNG: 0..65535).
SliceWriteResult write_frames(const std::vector<FramePose>& frames, const std::vector<LabelImage2D>& images,
                              const std::vector<sections::LabelInfo>& labels, const std::string& dir,
                              const std::string& ext = "png", sections::ReadNotes* notes = nullptr);

}  // namespace xsect::ingest
