#!/usr/bin/env bash
# The main job on the bundled default: four-sphere phantom (15 labelled domains) sliced by
# 20 oblique full planes, each circle drawn as a 32-gon (the phantom's oblique default is 12,
# sized like the paper's example; 32 is closer to a segmentation's contours) ->
# reconstruction (exact partition, then full fairing: the rounder level, measured closer to
# the truth than light on smooth objects cut by full planes) -> validation -> picture.
# (Other families: `xsect phantom spheres --planes parallel|orthogonal|fan`; fan = partial
# frames, docs/phantoms.md.)
# Usage: scripts/demo.sh [OUTDIR]   (default: ./xsect-demo)
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
out="$(realpath -m "${1:-xsect-demo}")"
"$here/scripts/install-deps.sh"
build="$here/build"
cmake -S "$here" -B "$build" -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build "$build" -j"$(nproc)" --target xsect
x="$build/tools/xsect"
mkdir -p "$out"
"$x" phantom spheres --planes oblique --segments 32 -o "$out/phantom"
"$x" reconstruct "$out/phantom/sections.json" -o "$out/reconstruction" --fair full
"$x" validate "$out/reconstruction" --sections "$out/phantom/sections.json"
if "$x" --help | grep -q "^  render"; then
  xvfb-run -a "$x" render "$out/reconstruction" -o "$out/picture.png" --sections
fi
echo "results: $out"
