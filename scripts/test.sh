#!/usr/bin/env bash
# Builds xsect (Release) and runs the whole test suite, slow tests included.
# Usage: scripts/test.sh [build-dir]    (XSECT_TEST_LABEL_EXCLUDE=slow to skip slow ones)
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
"$here/scripts/install-deps.sh"
build="${1:-$here/build}"
cmake -S "$here" -B "$build" -DCMAKE_BUILD_TYPE=Release -DXSECT_BUILD_TESTS=ON >/dev/null
cmake --build "$build" -j"$(nproc)"
cd "$build"
args=(--output-on-failure -j"$(nproc)" --timeout 1500)
[ -n "${XSECT_TEST_LABEL_EXCLUDE:-}" ] && args+=(-LE "$XSECT_TEST_LABEL_EXCLUDE")
ctest "${args[@]}"
