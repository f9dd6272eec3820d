#!/usr/bin/env bash
# molten-farm on a real one-node Slurm cluster (tests/farm/slurm_cluster.sh, the CTest fixture):
# a 4-part job array merged equals one molten-render run, every part reading the light cache the
# set-up job wrote; a part cancelled mid-run (scancel) is re-submitted by `collect`, which gives
# the identical image again. Exits 77 (skipped) when the cluster did not start.
# Usage: farm_slurm.sh <molten-render> <molten-imgtool> <molten-voxelize> <source dir> <cluster dir>
cluster=$5
if [ ! -f "$cluster/env" ]; then
  echo "farm_slurm: skipped: the test cluster is not running (no $cluster/env: see the output of" \
       "the farm_cluster_start test for why Slurm could not start)" >&2
  exit 77
fi
source "$(dirname "${BASH_SOURCE[0]}")/common.sh"
source "$cluster/env"
tools=(--render "$render" --imgtool "$imgtool")

make_scene "$work/scene"
"$render" "$work/scene/scene.pbrt" --outfile "$work/single.exr" --quiet --nthreads 2

# 1. A 4-task array and its merge.
"$farm" submit "$work/scene/scene.pbrt" --tasks 4 --out "$work/array" "${tools[@]}" --wait \
  -- --time=5 > "$work/submit.txt" || fail "submit --wait failed: $(cat "$work/submit.txt")"
same_image "$work/array/final.exr" "$work/single.exr"
test -s "$work/array/final.png" || fail "no final.png"
grep -q "array job [0-9]*: 4 parts (0-3)" "$work/array/farm.log" || fail "not one 4-task array"
for part in "$work"/array/parts/part-*.json; do
  [ "$(json_field "$part" light_cache)" = read ] || fail "$part did not read the light cache"
done

# 2. One part cancelled while it runs (parts of 1024 samples per pixel: about 1.7 s each on an
# idle 2-core machine, against 0.1 s between polls); collect re-submits only it.
"$farm" submit "$work/scene/scene.pbrt" --tasks 4 --spp 4096 --out "$work/cancel" "${tools[@]}" \
  > /dev/null
array=$(/usr/bin/python3 -c 'import json, sys
print([j["id"] for j in json.load(open(sys.argv[1]))["jobs"] if j["kind"] == "array"][0])' \
  "$work/cancel/plan.json")
victim=""
for _ in $(seq 300); do
  victim=$(squeue -h -r -j "$array" -t RUNNING -o %K | awk "NR == 1")
  [ -n "$victim" ] && break
  sleep 0.1
done
[ -n "$victim" ] || fail "no part of array $array started running"
scancel "${array}_${victim}"
for _ in $(seq 600); do
  squeue -h -j "$array" -t PENDING,RUNNING,COMPLETING | grep -q . || break
  sleep 0.1
done
"$farm" status "$work/cancel" > "$work/status.txt"
grep -q "part $victim .*failed (CANCELLED)" "$work/status.txt" ||
  fail "status does not show part $victim cancelled: $(cat "$work/status.txt")"
test ! -e "$work/cancel/final.exr" || fail "merged despite a cancelled part"
# The cancelled part may leave the image it had when SIGTERM came (molten-render writes partial
# images on a signal), but never a complete one.
victim_part=$work/cancel/parts/part-$(printf %04d "$victim")
left="no image"
if [ -e "$victim_part.json" ]; then
  [ "$(json_field "$victim_part.json" interrupted)" = True ] ||
    fail "part $victim finished before it was cancelled"
  left="a partial image"
fi
"$farm" collect "$work/cancel" --wait > "$work/collect.txt" ||
  fail "collect failed: $(cat "$work/collect.txt")"
grep -q "1 to re-run ($victim)" "$work/collect.txt" ||
  fail "collect did not re-run only part $victim: $(cat "$work/collect.txt")"
"$render" "$work/scene/scene.pbrt" --spp 4096 --outfile "$work/single4096.exr" --quiet --nthreads 2
same_image "$work/cancel/final.exr" "$work/single4096.exr"
"$farm" status "$work/cancel" > "$work/status.txt"
grep -q "parts: 4/4 done" "$work/status.txt" || fail "status after collect"
echo "farm_slurm: ok (part $victim of array $array cancelled, leaving $left, and collected)"
