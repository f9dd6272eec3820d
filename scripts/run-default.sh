#!/usr/bin/env bash
# README command (1): install what is missing, build, then run the main job on the bundled data:
# the procedural snail (120K triangles) -> molten-voxelize (height rule) -> out/, with the grid
# summary printed. Usage: scripts/run-default.sh [--preset release|ci]
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
cd "$here"

preset=release
if [ "${1:-}" = "--help" ] || [ "${1:-}" = "-h" ]; then
  echo "Usage: scripts/run-default.sh [--preset release|ci]"
  echo "Builds molten, generates out/snail.ply with molten-snail and voxelizes it into"
  echo "out/snail_emission.vdb (height rule, 256 voxels across), printing the grid summary."
  exit 0
fi
if [ "${1:-}" = "--preset" ]; then preset=$2; shift 2; fi

scripts/install-deps.sh
export MOLTEN_COMPILER_LAUNCHER=${MOLTEN_COMPILER_LAUNCHER:-$(command -v ccache || true)}
cmake --preset "$preset"
cmake --build --preset "$preset" -j "$(nproc)" --target molten-snail molten-voxelize
bin=build/$([ "$preset" = ci ] && echo release || echo "$preset")/apps

mkdir -p out
"$bin/snail/molten-snail" -o out/snail.ply --triangles 120000
"$bin/voxelize/molten-voxelize" out/snail.ply -o out/snail_emission.vdb --resolution 256 \
  --rule height --axis y --bottom-value 1 --top-value 0.2 --ramp smoothstep
