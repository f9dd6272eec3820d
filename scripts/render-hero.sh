#!/usr/bin/env bash
# The hero render: data/scenes/glassblower.pbrt (or --scene) at its full 2880x1920 as two
# independent renders of half the spp each (seeds 1 and 2), merged, with the error of the average estimated without a
# reference: MSE(average) ~ mean((A - B)^2)/4 = MSE(A, average).
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)

usage() {
  cat <<'EOF'
Usage: scripts/render-hero.sh [options]
Renders data/scenes/glassblower.pbrt (the glassblower's bench lit by the 120K-triangle glowing
glass snail, voxel size from the camera) as two independent half-spp renders A (seed 1) and B
(seed 2), merges them into NAME.exr / NAME.png (NAME: the scene's, e.g. glassblower) and estimates the relative MSE of the merged image from their difference:
  relMSE(mean)      = mean((A-B)^2)/4 / mean(M^2)          (M: the merged image)
  relMSE(per pixel) = mean((A-B)^2/4 / (M^2 + 0.01))       (molten-imgtool diff's relMSE)
Everything goes into the output folder: the pipeline log, A.exr, B.exr, their stats JSON, the
merged image and hero-record.txt (command, spp, wall times, peak memory, the estimates). With
--cropwindow it renders only that part of the frame and also predicts, assuming relMSE ~ 1/spp,
the spp where relMSE(mean) reaches 1e-3 and the full-frame render time at that spp.

Options:
  --scene FILE          a scene of data/scenes/ made by `pipeline.py mesh` (default
                        data/scenes/glassblower.pbrt; data/scenes/snail.pbrt was the first hero)
  --spp N               total samples per pixel, even (default 128)
  --out DIR             output folder (default out/hero)
  --resolution W H      Film size (default: the scene's 2880 1920)
  --cropwindow X0 X1 Y0 Y1   render only this NDC window (for measuring)
  --triangles N         snail triangles (default 120000)
  --pixels-per-voxel K  voxel size from the camera (default 1, HERO_PIXELS_PER_VOXEL in
                        scripts/pipeline.py: its voxel error stays a tenth of 1e-3)
  --threads N           worker threads (default: all cores)
  --build DIR           build folder (default build/release, else build/ci)
The tools must be built (scripts/run-default.sh or cmake --build --preset release).
EOF
}

command_line="$*"
spp=128
scene=$here/data/scenes/glassblower.pbrt
out=$here/out/hero
build=""
pipeline_args=()
render_args=()
crop=()
while [ $# -gt 0 ]; do
  case "$1" in
    -h|--help) usage; exit 0 ;;
    --scene) scene=$2; shift 2 ;;
    --spp) spp=$2; shift 2 ;;
    --out) out=$2; shift 2 ;;
    --resolution) pipeline_args+=(--resolution "$2" "$3"); shift 3 ;;
    --cropwindow) crop=("$2" "$3" "$4" "$5"); shift 5 ;;
    --triangles) pipeline_args+=(--triangles "$2"); shift 2 ;;
    --pixels-per-voxel) pipeline_args+=(--pixels-per-voxel "$2"); shift 2 ;;
    --threads) pipeline_args+=(--threads "$2"); render_args+=(--nthreads "$2"); shift 2 ;;
    --build) build=$2; shift 2 ;;
    *) echo "render-hero: unknown option '$1' (see --help)" >&2; exit 1 ;;
  esac
done
if ! [[ $spp =~ ^[0-9]+$ ]] || [ "$spp" -lt 2 ] || [ $((spp % 2)) -ne 0 ]; then
  echo "render-hero: --spp must be an even number >= 2 (got '$spp')" >&2
  exit 1
fi
half=$((spp / 2))
[ -f "$scene" ] || { echo "render-hero: no scene file '$scene'" >&2; exit 1; }
name=$(basename "$scene" .pbrt)
case " ${pipeline_args[*]} " in
  *" --pixels-per-voxel "*) ;;
  *) pipeline_args+=(--pixels-per-voxel "$(cd "$here/scripts" && /usr/bin/python3 -c \
       'import pipeline; print(pipeline.HERO_PIXELS_PER_VOXEL)')") ;;
esac
if [ ${#crop[@]} -gt 0 ]; then
  pipeline_args+=(--cropwindow "${crop[@]}")
  render_args+=(--cropwindow "${crop[@]}")
fi
build=$(/usr/bin/python3 "$here/scripts/moltenlib.py" build ${build:+--build "$build"} \
          snail voxelize render imgtool)
pipeline_args+=(--build "$build")
render=$build/apps/render/molten-render
imgtool=$build/apps/imgtool/molten-imgtool
mkdir -p "$out"
log=$out/pipeline.log
seconds_since() { awk -v t0="$1" -v t1="$(date +%s.%N)" 'BEGIN { printf "%.2f", t1 - t0 }'; }
start=$(date +%s.%N)

# A: the pipeline makes the snail, voxelizes it for this camera and renders seed 1.
# Both renders checkpoint every 10 minutes (an interrupted one continues with molten-render
# --resume) and share one per-face power estimate through the light cache.
cache=$out/light-cache.bin
rm -f "$cache"
/usr/bin/python3 "$here/scripts/pipeline.py" mesh --scene "$scene" --out "$out" \
  --spp "$half" --seed 1 --light-cache "$cache" --checkpoint-interval 600 "${pipeline_args[@]}"
mv "$out/$name.exr" "$out/A.exr"
mv "$out/$name-stats.json" "$out/A-stats.json"
rm -f "$out/$name.png"

step() {  # step NAME COMMAND...: logged like the pipeline's steps; the first failure stops the run
  local name=$1
  shift
  echo "[$(date +%H:%M:%S)] $name: $*" | tee -a "$log"
  local t0 rc=0
  t0=$(date +%s.%N)
  "$@" >> "$log" 2>&1 || rc=$?
  echo "  -> exit $rc, wall $(seconds_since "$t0") s" >> "$log"
  if [ $rc -ne 0 ]; then
    tail -n 15 "$log" >&2
    echo "render-hero: step '$name' failed with exit code $rc (see $log)" >&2
    exit $rc
  fi
}
step render-B "$render" "$out/$name.pbrt" --outfile "$out/B.exr" --stats "$out/B-stats.json" \
  --spp "$half" --seed 2 --quiet --light-cache "$cache" --checkpoint-interval 600 \
  "${render_args[@]}"
step merge "$imgtool" merge -o "$out/$name.exr" "$out/A.exr" "$out/B.exr"
step topng "$imgtool" topng "$out/$name.exr" "$out/$name.png"
# An all-zero image of the same window: the scene's camera and film with an empty world.
sed '/^WorldBegin/q' "$out/$name.pbrt" > "$out/empty.pbrt"
step black "$render" "$out/empty.pbrt" --outfile "$out/black.exr" --spp 1 --quiet "${render_args[@]}"
"$imgtool" diff "$out/A.exr" "$out/$name.exr" > "$out/A-vs-merged.txt"
"$imgtool" diff "$out/$name.exr" "$out/black.exr" > "$out/merged-vs-black.txt"
total=$(seconds_since "$start")

/usr/bin/python3 - "$out" "$spp" "$total" "$command_line" "$here" "$scene" "${crop[@]}" <<'EOF' | tee "$out/hero-record.txt"
import json, re, sys, time, os
out, spp, total, argv, root, scene = sys.argv[1], int(sys.argv[2]), float(sys.argv[3]), *sys.argv[4:7]
crop = sys.argv[7:]
def shown(path):  # paths under the repository are recorded relative to it
    path = os.path.abspath(path)
    return os.path.relpath(path, root) if path.startswith(os.path.abspath(root) + os.sep) else path
name = os.path.splitext(os.path.basename(scene))[0]
def field(path, name):
    return float(re.search(r"^%s (\S+)" % name, open(path).read(), re.M).group(1))
mse = field(f"{out}/A-vs-merged.txt", "MSE")             # = mean((A-B)^2)/4
per_pixel = field(f"{out}/A-vs-merged.txt", "relMSE")
mean_square = field(f"{out}/merged-vs-black.txt", "MSE")  # mean(M^2)
stats = [json.load(open(f"{out}/{x}-stats.json")) for x in "AB"]
render_s = sum(s["phases_seconds"]["render"] for s in stats)
setup_s = [sum(v for k, v in s["phases_seconds"].items() if k != "render") for s in stats]
rel = mse / mean_square
print(f"hero render of {shown(scene)}, {time.strftime('%Y-%m-%d %H:%M UTC', time.gmtime())}")
print(f"command: scripts/render-hero.sh {argv}")
print(f"machine: {os.cpu_count()} cores, load average {os.getloadavg()[0]:.1f} at the end")
print(f"spp: {spp} = 2 x {spp // 2} (seeds 1 and 2); threads {stats[0]['threads']}")
print(f"wall time: {total:.1f} s in all; render phases {render_s:.1f} s; setup (parse + BVH + face power) "
      f"{setup_s[0]:.1f} s and {setup_s[1]:.1f} s")
print(f"peak memory: {max(s['peak_memory_mib'] for s in stats):.0f} MiB (molten-render)")
print(f"NaN/Inf samples: {sum(s['nonfinite_samples'] for s in stats)}, interior escapes: "
      f"{sum(s['interior_escapes'] for s in stats)}")
print(f"estimated MSE of the merged image mean((A-B)^2)/4: {mse:.4g}; mean(M^2) {mean_square:.4g}")
print(f"relative MSE (mean): {rel:.4g}   relative MSE (per pixel, +0.01): {per_pixel:.4g}")
if crop:
    x0, x1, y0, y1 = map(float, crop)
    area = (x1 - x0) * (y1 - y0)
    need = spp * rel / 1e-3
    per_sample = render_s / spp / area
    print(f"crop window {' '.join(crop)} ({100 * area:.1f}% of the frame): one full-frame sample per "
          f"pixel takes {per_sample:.1f} s of render phase")
    print(f"prediction (relMSE ~ 1/spp): relMSE(mean) < 1e-3 needs about {need:.0f} spp; the full frame "
          f"at that spp takes about {need * per_sample / 3600:.1f} h plus setup")
print(f"picture: {shown(out)}/{name}.png (float image: {shown(out)}/{name}.exr)")
EOF
