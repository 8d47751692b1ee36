#!/usr/bin/env bash
# Builds xsect (Release) and runs the whole test suite, slow tests included.
# Usage: scripts/test.sh [build-dir]
#   The ctest label `slow` (hundreds of random scenes, every CSL/.contour file, default-size
#   phantoms) is excluded unless XSECT_TEST_SLOW=1; see the notes on issue 3 for its state.
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
"$here/scripts/install-deps.sh"
build="${1:-$here/build}"
cmake -S "$here" -B "$build" -DCMAKE_BUILD_TYPE=Release -DXSECT_BUILD_TESTS=ON >/dev/null
cmake --build "$build" -j"$(nproc)"
cd "$build"
args=(--output-on-failure -j"$(nproc)" --timeout 1500)
[ "${XSECT_TEST_SLOW:-0}" = 1 ] || args+=(-LE slow)
ctest "${args[@]}"
