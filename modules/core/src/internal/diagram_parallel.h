#pragma once
// PRIVATE to xsect::core. The pool's parallel loop lives in xsect::meshing (shared with the
// fairing's guard: one pool per process).
#include "xsect/meshing/parallel.h"

namespace xsect::core::internal {
using meshing::parallel_for;
using meshing::run_on_pool;
}  // namespace xsect::core::internal
