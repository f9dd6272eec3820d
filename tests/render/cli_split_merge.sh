#!/usr/bin/env bash
# End-to-end: molten-render renders a scene whole and in two --spp-range pieces; molten-imgtool
# merges the pieces and diff must find them equal to float round-off. Also checks error exits.
# Usage: cli_split_merge.sh <molten-render> <molten-imgtool>
set -euo pipefail
render=$1
imgtool=$2
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
cat > "$dir/scene.pbrt" <<'SCENE'
LookAt 0 1 -4  0 0.5 0  0 1 0
Camera "perspective" "float fov" 50
Film "rgb" "integer xresolution" 20 "integer yresolution" 12 "string filename" "film.exr"
Sampler "paddedsobol" "integer pixelsamples" 8
WorldBegin
LightSource "infinite" "rgb L" [0.5 0.5 0.5]
AttributeBegin
  Material "dielectric"
  Translate 0 0.5 0
  Shape "sphere" "float radius" 0.5
AttributeEnd
Shape "trianglemesh" "point3 P" [-5 0 -5  5 0 -5  5 0 5  -5 0 5] "integer indices" [0 1 2 0 2 3]
SCENE
"$render" "$dir/scene.pbrt" --outfile "$dir/whole.exr" --quiet --stats "$dir/stats.json" --png "$dir/whole.png"
"$render" "$dir/scene.pbrt" --outfile "$dir/a.exr" --spp-range 0:5 --quiet --nthreads 1
"$render" "$dir/scene.pbrt" --outfile "$dir/b.exr" --spp-range 5:8 --quiet --nthreads 2
"$imgtool" merge -o "$dir/merged.exr" "$dir/a.exr" "$dir/b.exr"
"$imgtool" diff "$dir/merged.exr" "$dir/whole.exr" --metric max --fail-above 1e-5
"$imgtool" stats "$dir/merged.exr" | grep -q "molten:samples: 8"
"$imgtool" topng "$dir/merged.exr" "$dir/merged.png" --exposure 1
test -s "$dir/whole.png" && test -s "$dir/merged.png"
grep -q '"nonfinite_samples": 0' "$dir/stats.json"
# Every phase of set-up and the render is timed.
for phase in parse grid_load input_hash bvh_build light_power light_sampler render; do
  grep -q "\"$phase\": [0-9]" "$dir/stats.json" || { echo "no phase $phase"; cat "$dir/stats.json"; exit 1; }
done
# A scene error exits 2 with file:line:column and leaves no output behind.
echo 'WorldBegin Shape "cone"' > "$dir/bad.pbrt"
set +e
"$render" "$dir/bad.pbrt" --outfile "$dir/bad.exr" --quiet 2> "$dir/err.txt"
rc=$?
set -e
test "$rc" -eq 2
grep -q "bad.pbrt:1:12: unsupported shape type" "$dir/err.txt"
test ! -e "$dir/bad.exr"
# A bad --spp-range is a usage error (exit 1).
set +e
"$render" "$dir/scene.pbrt" --outfile "$dir/c.exr" --spp-range 4:99 --quiet 2> /dev/null
rc=$?
set -e
test "$rc" -eq 1
echo "cli_split_merge: ok"
