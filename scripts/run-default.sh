#!/usr/bin/env bash
# README command (1): install what is missing, build, then run the main job on the bundled data:
# the procedural snail (120K triangles) -> molten-voxelize (height rule) -> out/snail_emission.vdb
# -> molten-render of data/scenes/snail-preview.pbrt (the glass snail as a VolumeLight) ->
# out/snail.exr + out/snail.png; and the bundled CSV grids in data/grids/ -> out/grids/*.vdb.
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
cd "$here"

if [ "${1:-}" = "--help" ] || [ "${1:-}" = "-h" ]; then
  echo "Usage: scripts/run-default.sh"
  echo "Installs missing Debian packages, builds the release preset, generates out/snail.ply with"
  echo "molten-snail, voxelizes it into out/snail_emission.vdb (height rule, 256 voxels across),"
  echo "renders data/scenes/snail-preview.pbrt to out/snail.exr and out/snail.png, and converts"
  echo "data/grids/*.csv to out/grids/*.vdb, printing every grid's summary."
  exit 0
fi

scripts/install-deps.sh
export MOLTEN_COMPILER_LAUNCHER=${MOLTEN_COMPILER_LAUNCHER:-$(command -v ccache || true)}
cmake --preset release >/dev/null
cmake --build --preset release -j "$(nproc)" --target molten-snail molten-voxelize molten-render molten-csv2vdb
bin=build/release/apps

mkdir -p out/grids
"$bin/snail/molten-snail" -o out/snail.ply --triangles 120000
"$bin/voxelize/molten-voxelize" out/snail.ply -o out/snail_emission.vdb --resolution 256 \
  --rule height --axis y --bottom-value 1 --top-value 0.2 --ramp smoothstep
cp data/scenes/snail-preview.pbrt out/
"$bin/render/molten-render" out/snail-preview.pbrt --outfile out/snail.exr --png out/snail.png \
  --stats out/snail-stats.json
"$bin/csv2vdb/molten-csv2vdb" data/grids/sphere_3x3x3.csv out/grids/sphere_3x3x3.vdb \
  --voxel-size 0.6666667 --origin -1 -1 -1 --cell-centered --summary
"$bin/csv2vdb/molten-csv2vdb" data/grids/ember_rgb_4x3x2.csv out/grids/ember_rgb.vdb \
  --dims 4 3 2 --order xyz --grid-name Le --summary
echo "run-default: the picture is $here/out/snail.png (float image: out/snail.exr);"
echo "            snail.ply, snail_emission.vdb, snail-stats.json and grids/ are beside it"
