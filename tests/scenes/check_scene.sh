#!/usr/bin/env bash
# One scene of data/scenes/ end to end at a tiny size: its pipeline (scripts/pipeline.py) makes the
# files it needs and renders it; the render must have no NaN/Inf (molten-render --stats and
# molten-imgtool stats) and no warning (issue 18), and the glass must glow: a render of a crop
# window inside the glass has a mean above MIN_MEAN in CHANNEL (R, G or B: the glow's colour).
# Usage: check_scene.sh BUILD_DIR SCENE_NAME "X0 X1 Y0 Y1" CHANNEL MIN_MEAN mesh|csv [PIPELINE_ARGS...]
set -euo pipefail
build=$1 name=$2 glass=$3 channel=$4 min_mean=$5 pipeline=$6
shift 6
src=$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
/usr/bin/python3 "$src/scripts/pipeline.py" "$pipeline" --scene "$src/data/scenes/$name.pbrt" \
  --build "$build" --out "$dir" --resolution 48 32 --spp 2 "$@" > "$dir/stdout.txt"
test -s "$dir/pipeline.log" && test -s "$dir/$name.png"
grep -q "picture: $dir/$name.png" "$dir/stdout.txt"
grep -q '"nonfinite_samples": 0' "$dir/$name-stats.json"
# The bundled scenes are what they mean: molten-render warns about nothing in them.
grep -q '"warnings": \[\]' "$dir/$name-stats.json" || { cat "$dir/$name-stats.json"; exit 1; }
"$build/apps/imgtool/molten-imgtool" stats "$dir/$name.exr" > "$dir/stats.txt"
# channel min max mean NaN Inf: no NaN or Inf in any channel
awk 'NF == 6 && $1 ~ /^[RGBA]$/ { rows++; if ($5 != 0 || $6 != 0) bad = 1 }
     END { exit (rows == 4 && !bad) ? 0 : 1 }' "$dir/stats.txt" || { cat "$dir/stats.txt"; exit 1; }
# shellcheck disable=SC2086 # the crop window is four words
"$build/apps/render/molten-render" "$dir/$name.pbrt" --outfile "$dir/glass.exr" --spp 2 --quiet \
  --cropwindow $glass
"$build/apps/imgtool/molten-imgtool" stats "$dir/glass.exr" > "$dir/glass.txt"
awk -v c="$channel" -v min="$min_mean" 'NF == 6 && $1 == c { mean = $4; found = 1 }
     END { printf "glass region: mean of %s %g (must exceed %g)\n", c, mean, min;
           exit (found && mean > min) ? 0 : 1 }' "$dir/glass.txt"
echo "check_scene $name: ok"
