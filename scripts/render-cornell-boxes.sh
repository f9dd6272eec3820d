#!/usr/bin/env bash
# Renders the shared pbrt-v4 Cornell boxes (../shared/data/pbrt/cornell-box/*.pbrt) into out/ as
# EXR + PNG + stats JSON. Usage: scripts/render-cornell-boxes.sh [spp] [build-dir]
# (default 64 spp; build/release, else build/ci)
set -euo pipefail
if [ "${1:-}" = "--help" ] || [ "${1:-}" = "-h" ]; then
  sed -n '2,4p' "$0" | sed 's/^# \{0,1\}//'
  exit 0
fi
here=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
spp=${1:-64}
build=$(/usr/bin/python3 "$here/scripts/moltenlib.py" build ${2:+--build "$2"} render)
data=${MOLTEN_SHARED_DATA_DIR:-$here/../shared/data}
mkdir -p "$here/out"
found=0
for scene in "$data"/pbrt/cornell-box/*.pbrt; do
  [ -f "$scene" ] || continue
  found=1
  name=$(basename "$scene" .pbrt)
  "$build/apps/render/molten-render" "$scene" --spp "$spp" --outfile "$here/out/$name.exr" \
    --png "$here/out/$name.png" --stats "$here/out/$name.json"
done
[ "$found" = 1 ] || { echo "render-cornell-boxes: no scenes in $data/pbrt/cornell-box" >&2; exit 1; }
