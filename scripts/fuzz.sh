#!/usr/bin/env bash
# Builds the libFuzzer targets (clang, AddressSanitizer + UBSan; preset `fuzz`) and runs them
# concurrently, each for a fixed time with a fixed seed: the CSV reader, the scene parser and
# the mesh readers (molten-render's PLY reader, molten-voxelize's OpenMesh readers). Fails on
# any crash, hang (> 2 s for one input), leak or sanitizer report; a failing input is left in
# build/fuzz/findings/ to be kept in fuzz/regressions/<target>/ as a regression test.
# Usage: scripts/fuzz.sh [SECONDS_PER_TARGET]   (default 60)
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
cd "$here"
if [ "${1:-}" = "--help" ] || [ "${1:-}" = "-h" ]; then
  sed -n '2,7p' "$0" | sed 's/^# \{0,1\}//'
  exit 0
fi
seconds=${1:-60}
export MOLTEN_COMPILER_LAUNCHER=${MOLTEN_COMPILER_LAUNCHER:-$(command -v ccache || true)}
cmake --preset fuzz >/dev/null
cmake --build --preset fuzz --target fuzz_csv_import fuzz_scene_parser fuzz_mesh_load

out=build/fuzz
shared=../shared/data
mkdir -p "$out/findings"

# corpus NAME: a fresh working corpus from the project's seeds and every regression input
# (inputs that once failed stay in the corpus for ever).
corpus() {
  local dir="$out/corpus/$1"
  rm -rf "$dir" && mkdir -p "$dir"
  cp fuzz/corpus/"$1"/* "$dir/"
  cp fuzz/regressions/"$1"/* "$dir/" 2>/dev/null || true
}
# seed DIR SELECTOR FILE: FILE's first 16 KiB (-max_len) behind an option byte (csv, mesh).
seed() {
  [ -f "$3" ] || return 0
  { printf "\\$(printf '%03o' "$2")"; head -c 16384 "$3"; } > "$1/seed-$(basename "$3")"
}

corpus csv
for f in data/grids/*.csv "$shared"/csv/*.csv "$shared"/csv/*.txt; do
  seed "$out/corpus/csv" 0 "$f"  # auto layout, strict
done
corpus scene
for f in data/scenes/*.pbrt "$shared"/pbrt/*/*.pbrt; do
  [ -f "$f" ] && cp "$f" "$out/corpus/scene/seed-$(basename "$f")"
done
corpus mesh
seed "$out/corpus/mesh" 0 data/meshes/snail_10k.ply  # render's reader, truncated: ends early
for f in "$shared"/meshes/*/*.obj "$shared"/meshes/*/*.off; do
  case "$f" in *.obj) selector=2 ;; *) selector=3 ;; esac
  seed "$out/corpus/mesh" "$selector" "$f"
done

# run TARGET CORPUS: one fuzzer in the background, its log in build/fuzz/TARGET.log.
pids=()
run() {
  echo "fuzz: $1 for ${seconds}s"
  "$out/fuzz/$1" "$out/corpus/$2" -max_total_time="$seconds" -timeout=2 -rss_limit_mb=2048 \
    -max_len=16384 -seed=1 -artifact_prefix="$out/findings/$2-" -print_final_stats=1 \
    > "$out/$1.log" 2>&1 &
  pids+=("$!:$1")
}
run fuzz_csv_import csv
run fuzz_scene_parser scene
run fuzz_mesh_load mesh

status=0
for entry in "${pids[@]}"; do
  pid=${entry%%:*}
  target=${entry#*:}
  if wait "$pid"; then
    echo "fuzz: $target passed: $(grep -a -m1 -o 'stat::number_of_executed_units: *[0-9]*' "$out/$target.log" || true)"
  else
    status=1
    echo "fuzz: $target FAILED; its log (build/fuzz/$target.log) ends:"
    tail -n 40 "$out/$target.log"
  fi
done
exit $status
