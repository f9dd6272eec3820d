#!/usr/bin/env bash
# README command (1): install what is missing, build the tools, then run the snail pipeline at
# preview settings: molten-snail (120K triangles) -> molten-voxelize (height rule, voxel size from
# the camera's pixel footprint) -> molten-render of data/scenes/snail.pbrt at 480x320, 16 spp ->
# out/snail/snail.exr + out/snail/snail.png; then the CSV pipeline on the original's 3x3x3 sphere
# grid -> out/sphere-grid/sphere-grid.png. Each folder holds its inputs, outputs and pipeline.log.
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
cd "$here"

if [ "${1:-}" = "--help" ] || [ "${1:-}" = "-h" ]; then
  cat <<'EOF'
Usage: scripts/run-default.sh
Installs missing Debian packages, builds the tools with the release preset, then runs
  scripts/pipeline.py mesh --out out/snail --resolution 480 320 --spp 16
(the 120K-triangle procedural snail, voxelized with the height rule at the voxel size the
camera needs, rendered from data/scenes/snail.pbrt: out/snail/snail.png and snail.exr) and
  scripts/pipeline.py csv --out out/sphere-grid --resolution 300 200 --spp 16
(data/grids/sphere_3x3x3.csv -> VDB -> data/scenes/sphere-grid.pbrt) and
  scripts/pipeline.py mesh --scene data/scenes/glassblower.pbrt --mesh out/snail/snail.ply
      --resolution 480 320 --spp 16 --exposure 2
(the same snail as the key light of a glassblower's bench: out/glassblower/glassblower.png).
Logs: out/*/pipeline.log.
The full-size hero frame is scripts/render-hero.sh (2880x1920, 128 spp: about 40 minutes on
2 cores); every script has --help.
EOF
  exit 0
fi

scripts/install-deps.sh
export MOLTEN_COMPILER_LAUNCHER=${MOLTEN_COMPILER_LAUNCHER:-$(command -v ccache || true)}
cmake --preset release >/dev/null
cmake --build --preset release -j "$(nproc)" \
  --target molten-snail molten-voxelize molten-render molten-csv2vdb molten-imgtool

/usr/bin/python3 scripts/pipeline.py mesh --build build/release --out out/snail \
  --resolution 480 320 --spp 16
/usr/bin/python3 scripts/pipeline.py csv --build build/release --out out/sphere-grid \
  --resolution 300 200 --spp 16
/usr/bin/python3 scripts/pipeline.py mesh --build build/release --scene data/scenes/glassblower.pbrt \
  --out out/glassblower --mesh out/snail/snail.ply --resolution 480 320 --spp 16 --exposure 2
echo "run-default: the picture is $here/out/snail/snail.png (float image: out/snail/snail.exr);"
echo "             the sphere grid is out/sphere-grid/sphere-grid.png, the glassblower's bench"
echo "             out/glassblower/glassblower.png; logs: out/*/pipeline.log"
