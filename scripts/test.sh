#!/usr/bin/env bash
# Builds xsect (Release) and runs the whole test suite, slow tests included.
# Usage: scripts/test.sh [build-dir]
#   The ctest label `slow` (300 random scenes, every CSL/.contour file in ../shared/data,
#   default-size phantoms; ~5 min on 2 cores) runs by default; XSECT_TEST_SLOW=0 skips it
#   for a quick local run.
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
"$here/scripts/install-deps.sh"
build="${1:-$here/build}"
cmake -S "$here" -B "$build" -DCMAKE_BUILD_TYPE=Release -DXSECT_BUILD_TESTS=ON >/dev/null
cmake --build "$build" -j"$(nproc)"
cd "$build"
args=(--output-on-failure -j"$(nproc)" --timeout 1500)
if [ "${XSECT_TEST_SLOW:-1}" = 0 ]; then args+=(-LE slow); fi
ctest "${args[@]}"
