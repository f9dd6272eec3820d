#!/usr/bin/env bash
# README command (1): install what is missing, build, and run the main job on the bundled data.
# For now the main job converts the bundled CSV grids in data/grids/ to sparse VDB grids in out/
# and prints their summaries; later tools extend it to the full snail pipeline.
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
cd "$here"

if [ "${1:-}" = "--help" ] || [ "${1:-}" = "-h" ]; then
  echo "Usage: scripts/run-default.sh"
  echo "Installs missing Debian packages, builds the release preset, converts data/grids/*.csv"
  echo "to out/grids/*.vdb and prints each grid's summary."
  exit 0
fi

scripts/install-deps.sh
export MOLTEN_COMPILER_LAUNCHER=${MOLTEN_COMPILER_LAUNCHER:-$(command -v ccache || true)}
cmake --preset release >/dev/null
cmake --build --preset release -j "$(nproc)"
bin=build/release/apps

mkdir -p out/grids
"$bin/csv2vdb/molten-csv2vdb" data/grids/sphere_3x3x3.csv out/grids/sphere_3x3x3.vdb \
  --voxel-size 0.6666667 --origin -1 -1 -1 --cell-centered --summary
"$bin/csv2vdb/molten-csv2vdb" data/grids/ember_rgb_4x3x2.csv out/grids/ember_rgb.vdb \
  --dims 4 3 2 --order xyz --grid-name Le --summary
echo "run-default: grids written to $here/out/grids/"
