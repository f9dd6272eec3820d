#!/usr/bin/env bash
# scripts/render-hero.sh (the glassblower's bench) on a tiny snail and frame: two half-spp renders
# merge into one image with the summed sample count, and the record holds the spp, the error
# estimates and a prediction.
# Usage: hero_small.sh BUILD_DIR
set -euo pipefail
build=$1
src=$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
"$src/scripts/render-hero.sh" --build "$build" --out "$dir" --resolution 48 32 --spp 4 \
  --triangles 2000 --pixels-per-voxel 4 --cropwindow 0.3 0.7 0.3 0.8 > "$dir/stdout.txt"
"$build/apps/imgtool/molten-imgtool" stats "$dir/glassblower.exr" | grep -q "molten:samples: 4"
test -s "$dir/glassblower.png"
grep -q "^spp: 4 = 2 x 2" "$dir/hero-record.txt"
grep -q "^relative MSE (mean): [0-9]" "$dir/hero-record.txt"
grep -q "^prediction (relMSE ~ 1/spp): relMSE(mean) < 1e-3 needs about [0-9]* spp" "$dir/hero-record.txt"
grep -q "^NaN/Inf samples: 0," "$dir/hero-record.txt"
set +e
"$src/scripts/render-hero.sh" --build "$build" --spp 3 > /dev/null 2>&1
rc=$?
set -e
test "$rc" -eq 1
echo "hero_small: ok"
