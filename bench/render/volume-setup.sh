#!/usr/bin/env bash
# VolumeLight setup time (docs/BENCHMARKS.md, section "VolumeLight setup"): a 120K-triangle
# glass sphere with a uniform emission field, rendered at 1 spp so that the time is the scene
# setup (PLY, VDB, Embree BVH and the per-face power estimate with powersamples 64).
# Usage: bench/render/volume-setup.sh [build-dir] [threads]
# (default build/release, else build/ci; 2 threads)
set -euo pipefail
if [ "${1:-}" = "--help" ] || [ "${1:-}" = "-h" ]; then
  sed -n '2,6p' "$0" | sed 's/^# \{0,1\}//'
  exit 0
fi
here=$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)
build=$(/usr/bin/python3 "$here/scripts/moltenlib.py" build ${1:+--build "$1"} render)
threads=${2:-2}
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT

/usr/bin/python3 "$here/bench/render/make_sphere_ply.py" "$out/sphere120k.ply" 120000
/usr/bin/python3 - "$out/field.vdb" <<'PY'
import sys, pyopenvdb as vdb
g = vdb.FloatGrid(0.0)
g.name = "emission"
g.transform = vdb.createLinearTransform(0.1)
g.fill((-15, -15, -15), (15, 15, 15), 2.0, True)
vdb.write(sys.argv[1], [g])
PY
cat > "$out/scene.pbrt" <<'PBRT'
LookAt 0 1.2 -4  0 0.6 0  0 1 0
Camera "perspective" "float fov" 45
Film "rgb" "integer xresolution" 64 "integer yresolution" 48
Sampler "independent" "integer pixelsamples" 1
WorldBegin
Material "diffuse" "rgb reflectance" [0.5 0.5 0.5]
Shape "bilinearmesh" "point3 P" [-10 0 -10  10 0 -10  -10 0 10  10 0 10] "integer indices" [0 1 2 3]
AttributeBegin
  Material "dielectric" "float eta" 1.5
  Translate 0 0.6 0
  Scale 0.6 0.6 0.6
  AreaLightSource "volume" "string filename" "field.vdb" "integer powersamples" 64
  Shape "plymesh" "string filename" "sphere120k.ply"
AttributeEnd
PBRT
"$build/apps/render/molten-render" "$out/scene.pbrt" --outfile "$out/image.exr" --quiet \
  --nthreads "$threads" --stats "$out/stats.json"
grep -o '"phases_seconds": {[^}]*}\|"lights": [0-9]*' "$out/stats.json"
