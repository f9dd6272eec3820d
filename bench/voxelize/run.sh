#!/usr/bin/env bash
# Voxelization benchmark (docs/BENCHMARKS.md, "Voxelization"): molten-voxelize against a bare
# OpenVDB meshToLevelSet call on the same mesh, at 256³ and 512³, with 1 and 2 threads.
# Usage: bench/voxelize/run.sh [BUILD_DIR] [REPEATS]   (default build/release, else build/ci; 3)
# Prints a Markdown table; each figure is the median of REPEATS runs.
set -euo pipefail
if [ "${1:-}" = "--help" ] || [ "${1:-}" = "-h" ]; then
  sed -n '2,5p' "$0" | sed 's/^# \{0,1\}//'
  exit 0
fi
here=$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)
build=$(/usr/bin/python3 "$here/scripts/moltenlib.py" build ${1:+--build "$1"} snail voxelize \
          mesh_to_level_set)
repeats=${2:-3}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT

mesh=$work/snail.ply
"$build/apps/snail/molten-snail" -o "$mesh" --triangles 120000 >/dev/null
tris=$("$build/apps/voxelize/molten-voxelize" --check "$mesh" | awk '/^triangles/ {print $2}')

median() { sort -g | awk '{a[NR]=$1} END {print a[int((NR+1)/2)]}'; }

echo "Mesh: molten-snail --triangles 120000 ($tris triangles). Median of $repeats runs."
echo
echo "| resolution | threads | bare meshToLevelSet s | bare peak MiB | voxelize+rule s | overhead | molten-voxelize total s | peak MiB | active voxels |"
echo "|---|---|---|---|---|---|---|---|---|"
for res in 256 512; do
  for threads in 1 2; do
    bare_t=(); bare_m=(); vox_t=(); tot_t=(); vox_m=()
    for ((i = 0; i < repeats; i++)); do
      read -r t m _ < <("$build/bench/voxelize/molten-bench-mesh-to-level-set" "$mesh" \
                          --resolution "$res" --threads "$threads")
      bare_t+=("$t"); bare_m+=("$m")
      out=$("$build/apps/voxelize/molten-voxelize" "$mesh" -o "$work/out.vdb" --resolution "$res" \
              --threads "$threads" --quiet)
      vox_t+=("$(echo "$out" | sed -n 's/.*voxelize \([0-9.]*\) s, rule \([0-9.]*\) s.*/\1 \2/p' | awk '{print $1 + $2}')")
      tot_t+=("$(echo "$out" | sed -n 's/.*total \([0-9.]*\) s.*/\1/p')")
      vox_m+=("$(echo "$out" | sed -n 's/.*peak memory \([0-9.]*\) MiB.*/\1/p')")
      voxels=$(echo "$out" | awk '/active voxels/ {print $3; exit}')
    done
    bt=$(printf '%s\n' "${bare_t[@]}" | median); bm=$(printf '%s\n' "${bare_m[@]}" | median)
    vt=$(printf '%s\n' "${vox_t[@]}" | median); tt=$(printf '%s\n' "${tot_t[@]}" | median)
    vm=$(printf '%s\n' "${vox_m[@]}" | median)
    overhead=$(awk -v a="$vt" -v b="$bt" 'BEGIN {printf "%+.0f%%", 100 * (a / b - 1)}')
    echo "| ${res}³ | $threads | $bt | $bm | $vt | $overhead | $tt | $vm | $voxels |"
  done
done
