# Shared by the farm tests (sourced): the tools, a scratch directory removed on exit, and a small
# VolumeLight scene (the bundled 10K-triangle snail with a coarse voxelized emission field).
# Expects: $1 molten-render, $2 molten-imgtool, $3 molten-voxelize, $4 the source directory.
set -euo pipefail
render=$1
imgtool=$2
voxelize=$3
source_dir=$4
farm=$source_dir/scripts/molten-farm
work=$(mktemp -d "${TMPDIR:-/tmp}/molten-farm-test.XXXXXX")
cleanups=()
cleanup() {
  local c
  for c in "${cleanups[@]}"; do eval "$c" || true; done
  rm -rf "$work"
}
trap cleanup EXIT

fail() {
  echo "FAIL: $*" >&2
  exit 1
}

# make_scene DIR [spp]: DIR/scene.pbrt with DIR/snail.ply and DIR/emission.vdb beside it.
make_scene() {
  local dir=$1 spp=${2:-16}
  mkdir -p "$dir"
  cp "$source_dir/data/meshes/snail_10k.ply" "$dir/snail.ply"
  "$voxelize" "$dir/snail.ply" -o "$dir/emission.vdb" --resolution 32 --rule height --axis y \
    --bottom-value 1 --top-value 0.2 --ramp smoothstep > /dev/null
  cat > "$dir/scene.pbrt" <<SCENE
LookAt 0.15 0.62 2.3   0.04 0.28 0   0 1 0
Camera "perspective" "float fov" 25
Film "rgb" "integer xresolution" 48 "integer yresolution" 32 "string filename" "scene.exr"
Sampler "paddedsobol" "integer pixelsamples" $spp
Integrator "path" "integer maxdepth" 6
WorldBegin
LightSource "infinite" "rgb L" [0.05 0.05 0.06]
Material "diffuse" "rgb reflectance" [0.4 0.3 0.2]
Shape "trianglemesh" "point3 P" [-3 0 -3  3 0 -3  3 0 3  -3 0 3] "integer indices" [0 1 2  0 2 3]
AttributeBegin
  Material "dielectric" "float eta" 1.5
  AreaLightSource "volume" "string filename" "emission.vdb" "rgb L" [1 0.45 0.12] "float scale" 3
                  "integer powersamples" 32
  Shape "plymesh" "string filename" "snail.ply"
AttributeEnd
SCENE
}

# same_image A B: equal to float round-off (the merge's weighted average).
same_image() {
  "$imgtool" diff "$1" "$2" --metric max --fail-above 1e-5 > "$work/diff.txt" ||
    fail "$1 differs from $2: $(tr '\n' ' ' < "$work/diff.txt")"
}

# json_field FILE KEY: the value of "KEY": in a stats file.
json_field() {
  /usr/bin/python3 -c 'import json, sys; print(json.load(open(sys.argv[1]))[sys.argv[2]])' "$1" "$2"
}
