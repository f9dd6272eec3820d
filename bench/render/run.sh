#!/usr/bin/env bash
# Renderer benchmark (docs/BENCHMARKS.md, section "Renderer"): for each scene, one process that
# first traces bare incoherent rays with rtcIntersect1 on the scene's own Embree BVH and then
# renders the scene (molten-bench-render), plus a whole-process molten-render run with --stats.
# Usage: bench/render/run.sh [build-dir] [threads]   (default build/release, else build/ci; 1)
set -euo pipefail
if [ "${1:-}" = "--help" ] || [ "${1:-}" = "-h" ]; then
  sed -n '2,5p' "$0" | sed 's/^# \{0,1\}//'
  exit 0
fi
here=$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)
build=$(/usr/bin/python3 "$here/scripts/moltenlib.py" build ${1:+--build "$1"} render bench_render)
threads=${2:-1}
data=${MOLTEN_SHARED_DATA_DIR:-$here/../shared/data}
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT

# The glass sphere as a 120K-triangle PLY mesh, the size of the issue's reference figure.
/usr/bin/python3 "$here/bench/render/make_sphere_ply.py" "$out/sphere120k.ply" 120000
sed -e 's|  Shape "sphere" "float radius" 0.6|  Scale 0.6 0.6 0.6\n  Shape "plymesh" "string filename" "sphere120k.ply"|' \
  "$here/bench/render/glass-sphere.pbrt" > "$out/glass-mesh.pbrt"
scenes=("$here/bench/render/glass-sphere.pbrt" "$out/glass-mesh.pbrt")
for f in "$data/pbrt/cornell-box/cornell-box.pbrt" "$data/pbrt/cornell-box/cornell-box-specular.pbrt"; do
  [ -f "$f" ] && scenes=("$f" "${scenes[@]}")
done

for scene in "${scenes[@]}"; do
  echo "== $(basename "$scene") (threads $threads)"
  "$build/bench/render/molten-bench-render" "$scene" --resolution 256 256 --spp 16 --nthreads "$threads" --repeat 3
  start=$(date +%s.%N)
  "$build/apps/render/molten-render" "$scene" --outfile "$out/image.exr" --spp 16 --nthreads "$threads" \
    --quiet --stats "$out/stats.json"
  end=$(date +%s.%N)
  echo "whole process: $(echo "$end - $start" | bc) s; $(grep -o '"mrays_per_second": [0-9.]*' "$out/stats.json"), $(grep -o '"mpaths_per_second": [0-9.]*' "$out/stats.json")"
done
