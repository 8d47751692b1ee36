#pragma once
/// xsect::eval validation of reconstructions (DESIGN.md §5), the checks behind
/// `xsect validate`. Exact predicates (CGAL) inside.
///  - per label: closed (every edge used an even number of times), consistently oriented,
///    no self-intersection, positive volume, winding number 0 or 1 everywhere (exact: no
///    part nested inside another part of the label, no cavity wall outside every solid);
///  - between labels: the interface mesh has no intersecting non-adjacent triangles and no
///    triangle lies inside a label it does not border (docs/output.md "Volume and the
///    winding rule");
///  - with sections: every input contour edge inside a known region lies on the mesh.
#include <string>
#include <vector>

#include "xsect/meshing/interface_mesh.h"
#include "xsect/sections/section_set.h"

namespace xsect::eval {

struct ValidationIssue {
  std::string check;    ///< "closed", "oriented", "self_intersection", "volume", "overlap",
                        ///< "interpolation", "labels"
  std::string where;    ///< e.g. "label 3", "section 's2' region 1 edge 17"
  std::string message;  ///< one line
};

struct ValidationResult {
  std::vector<ValidationIssue> issues;
  bool ok() const { return issues.empty(); }
};

/// All checks on an interface mesh (per-label surfaces derived from it). `sections` may be
/// null (then no interpolation check).
ValidationResult validate_interface_mesh(const meshing::InterfaceMesh& m,
                                         const sections::SectionSet* sections = nullptr);

/// Checks on one closed label surface alone (closed, oriented, self-intersection, volume).
ValidationResult validate_label_surface(const meshing::LabelSurface& s);

/// `xsect validate OUTDIR [--sections FILE]`: reads OUTDIR/interfaces.vtp and every
/// OUTDIR/label_<id>.* surface; checks each, and the interface mesh.
ValidationResult validate_output_dir(const std::string& outdir,
                                     const std::string& sections_path = {});

}  // namespace xsect::eval
