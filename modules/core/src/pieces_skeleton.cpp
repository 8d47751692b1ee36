// Extended image outside a nonconvex known region: exterior straight skeleton made exact.
#include "internal/pieces_exterior.h"
#include "xsect/common/errors.h"

namespace xsect::core::internal {

std::vector<LabelledConvex2> extend_image_skeleton(const sections::Section& sec,
                                                   const std::vector<KnownPolygonRuns>&,
                                                   const Ring2E&) {
  throw InputError("", sec.id, "known",
                   "nonconvex known regions, holes in them and several known polygons per "
                   "section are not supported yet",
                   "use one convex known polygon per section");
}

}  // namespace xsect::core::internal
