#!/usr/bin/env bash
# The README's comparison figures: area-vs-volume, blue-glass and sphere-grid through their
# pipelines into out/figures/<scene>/, their PNGs copied to docs/images/.
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
width=480 height=320 spp=64
build_args=()
while [ $# -gt 0 ]; do
  case "$1" in
    -h|--help)
      cat <<'HELP'
Usage: scripts/render-figures.sh [--resolution W H] [--spp N] [--build DIR]
Renders data/scenes/{area-vs-volume,blue-glass,sphere-grid}.pbrt with scripts/pipeline.py
(default 480x320, 64 spp) into out/figures/<scene>/ and copies the PNGs to docs/images/.
HELP
      exit 0 ;;
    --resolution) width=$2 height=$3; shift 3 ;;
    --spp) spp=$2; shift 2 ;;
    --build) build_args=(--build "$2"); shift 2 ;;
    *) echo "render-figures: unknown option '$1' (see --help)" >&2; exit 1 ;;
  esac
done
pipeline() { /usr/bin/python3 "$here/scripts/pipeline.py" "$@"; }
common=(--resolution "$width" "$height" --spp "$spp" "${build_args[@]}")
out=$here/out/figures
pipeline csv --scene "$here/data/scenes/area-vs-volume.pbrt" --out "$out/area-vs-volume" "${common[@]}" \
  --csv "$here/data/scenes/uniform_4x4x4.csv" \
  -- --dims 4 4 4 --order xyz --voxel-size 0.5 --origin -1 -1 -1 --cell-centered
pipeline csv --scene "$here/data/scenes/sphere-grid.pbrt" --out "$out/sphere-grid" "${common[@]}"
pipeline mesh --scene "$here/data/scenes/blue-glass.pbrt" --out "$out/blue-glass" "${common[@]}" \
  --mesh "$here/data/meshes/snail_10k.ply" \
  -- --rule height --axis y --bottom-value 1 --top-value 0.3 --color 0.1 0.35 1
for scene in area-vs-volume sphere-grid blue-glass; do
  cp "$out/$scene/$scene.png" "$here/docs/images/$scene.png"
done
echo "render-figures: docs/images/{area-vs-volume,sphere-grid,blue-glass}.png (logs: $out/*/pipeline.log)"
