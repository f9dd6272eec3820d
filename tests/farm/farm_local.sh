#!/usr/bin/env bash
# molten-farm without a cluster: --local 2 (sample ranges, then tiles too) gives the image of one
# molten-render run; every part reads the light cache the set-up wrote; a light cache made for
# another grid or other light parameters is rejected by name; a failing step fails loudly.
# Usage: farm_local.sh <molten-render> <molten-imgtool> <molten-voxelize> <source dir>
source "$(dirname "${BASH_SOURCE[0]}")/common.sh"

for sub in "" submit status collect; do
  "$farm" $sub --help > "$work/help.txt" || fail "molten-farm $sub --help exits non-zero"
  grep -q "usage" "$work/help.txt" || fail "molten-farm $sub --help prints no usage"
done

make_scene "$work/scene"
"$render" "$work/scene/scene.pbrt" --outfile "$work/single.exr" --quiet --nthreads 2

"$farm" submit "$work/scene/scene.pbrt" --tasks 3 --out "$work/ranges" --local 2 \
  --render "$render" --imgtool "$imgtool" > "$work/submit.txt"
same_image "$work/ranges/final.exr" "$work/single.exr"
test -s "$work/ranges/final.png" || fail "no final.png"
[ "$(json_field "$work/ranges/logs/setup-stats.json" light_cache)" = written ] ||
  fail "the set-up did not write the light cache"
for part in "$work"/ranges/parts/part-*.json; do
  [ "$(json_field "$part" light_cache)" = read ] || fail "$part did not read the light cache"
done
"$farm" status "$work/ranges" > "$work/status.txt"
grep -q "parts: 3/3 done" "$work/status.txt" || fail "status does not count 3/3 done"
grep -q "part 2 done" "$work/ranges/farm.log" || fail "farm.log records no part"

# A lost part: collect renders only it again, then merges.
rm "$work/ranges/parts/part-0001.exr" "$work/ranges/final.exr"
"$farm" collect "$work/ranges" --local 2 > "$work/collect.txt"
grep -q "1 to re-run (1)" "$work/collect.txt" || fail "collect: $(cat "$work/collect.txt")"
same_image "$work/ranges/final.exr" "$work/single.exr"

"$farm" submit "$work/scene/scene.pbrt" --tasks 2 --tiles 2x2 --out "$work/tiles" --local 2 \
  --render "$render" --imgtool "$imgtool" > /dev/null
same_image "$work/tiles/final.exr" "$work/single.exr"

# Stale caches: another grid (same file name, other values), other powersamples.
cache=$work/ranges/light.cache
cp "$cache" "$work/cache.before"
cp -r "$work/scene" "$work/other-grid"
"$voxelize" "$work/other-grid/snail.ply" -o "$work/other-grid/emission.vdb" --resolution 32 \
  --rule height --axis y --bottom-value 2 --top-value 0.2 --ramp smoothstep > /dev/null
sed 's/"integer powersamples" 32/"integer powersamples" 16/' "$work/scene/scene.pbrt" \
  > "$work/scene/fewer-samples.pbrt"
for stale in "$work/other-grid/scene.pbrt" "$work/scene/fewer-samples.pbrt"; do
  set +e
  "$render" "$stale" --light-cache "$cache" --outfile "$work/stale.exr" --quiet 2> "$work/err.txt"
  rc=$?
  set -e
  [ "$rc" -eq 2 ] || fail "a stale light cache gave exit $rc, not 2 ($stale)"
  grep -q "$cache: stale light cache, not used" "$work/err.txt" ||
    fail "no clear stale-cache message: $(cat "$work/err.txt")"
  test ! -e "$work/stale.exr" || fail "a render with a stale cache wrote an image"
done
cmp -s "$cache" "$work/cache.before" || fail "the rejected cache was modified"

# The first failing step stops the run with its command and log.
set +e
"$farm" submit "$work/scene/scene.pbrt" --tasks 2 --out "$work/broken" --local 2 \
  --render "$render" --imgtool "$imgtool" --render-arg=--no-such-option 2> "$work/err.txt"
rc=$?
set -e
[ "$rc" -eq 1 ] || fail "a failing set-up gave exit $rc"
grep -q "the set-up exited 1" "$work/err.txt" || fail "no clear failure: $(cat "$work/err.txt")"
grep -q "logs/setup.log ends with" "$work/err.txt" || fail "the failure names no log"
test ! -e "$work/broken/final.exr" || fail "a failed farm render wrote a final image"
echo "farm_local: ok"
