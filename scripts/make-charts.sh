#!/usr/bin/env bash
# Regenerates every chart (PNG + the CSV behind it) with one command: the line-integral chart,
# the speed-versus-accuracy charts, the stability charts, the sampler chart and the voxel-size
# chart. Each chart script finds the build itself (scripts/moltenlib.py) unless given one.
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)

usage() {
  cat <<USAGE
Usage: scripts/make-charts.sh [--quick] [--out-dir DIR] [--build BUILD]
Regenerates all charts into DIR (default docs/charts/), from executables in BUILD (also spelled
--build-dir; default build/release, else build/ci, whichever has them; build it first:
cmake --preset release && cmake --build --preset release):
  scripts/line_integrals_chart.py    line-integral error versus cost   line_integrals.*
  scripts/speed_accuracy_chart.py    RMSE versus render CPU time        speed_accuracy_{sphere,snail,sphere_small}.*
  scripts/stability_charts.py all    where methods fail                 stability_{midpoint,power,grazing,openmesh}.*
  scripts/sampler_chart.py           image error versus spp per sampler samplers.*
  scripts/voxel_size_chart.py        image error versus voxel size      voxel_size.*
--quick: toy settings (tiny images, few samples; about a minute or two), files named *_quick.*;
this is what CTest runs (test charts_quick) so that the charts cannot rot.
The full run takes about an hour on 2 shared cores. Stops at the first failing step.
USAGE
}

quick=() out="$here/docs/charts" build=()
while [ $# -gt 0 ]; do
  case "$1" in
    --quick) quick=(--quick) ;;
    --out-dir) out=$2; shift ;;
    --build|--build-dir) build=(--build "$2"); shift ;;
    -h|--help) usage; exit 0 ;;
    *) echo "make-charts.sh: unknown argument '$1' (see --help)" >&2; exit 1 ;;
  esac
  shift
done
mkdir -p "$out"
py=/usr/bin/python3
step() { echo "== make-charts: $*" >&2; "$@"; }

step "$py" "$here/scripts/line_integrals_chart.py" "${quick[@]}" --out-dir "$out" "${build[@]}"
speed=("$py" "$here/scripts/speed_accuracy_chart.py" --out-dir "$out" "${build[@]}")
if [ ${#quick[@]} -gt 0 ]; then
  step "${speed[@]}" --quick
else
  # The settings of the committed charts (docs/BENCHMARKS.md says why the snail is smaller).
  step "${speed[@]}" --scenes sphere
  step "${speed[@]}" --scenes snail --snail-triangles 30000 --snail-resolution 240 160
  step "${speed[@]}" --scenes sphere --sphere-radius 0.2 --sphere-height 1.2 --suffix _small \
    --methods "reference mode" "power, exact" "bvh, exact" --reference-spp 512
fi
step "$py" "$here/scripts/stability_charts.py" all "${quick[@]}" --out-dir "$out" "${build[@]}"
step "$py" "$here/scripts/sampler_chart.py" "${quick[@]}" --out-dir "$out" "${build[@]}"
step "$py" "$here/scripts/voxel_size_chart.py" "${quick[@]}" --out-dir "$out" "${build[@]}"
echo "make-charts: charts are in $out" >&2
