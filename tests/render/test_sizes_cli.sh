#!/usr/bin/env bash
# Absurd sizes are refused up front with the estimate, and leave no output file
# (docs/BAD_INPUTS.md, "Sizes, memory and interruption").
# Usage: test_sizes_cli.sh <molten-render> <molten-voxelize> <mesh.ply>
set -euo pipefail
render=$1
voxelize=$2
mesh=$3
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
fail() {
  echo "test_sizes_cli: $*" >&2
  exit 1
}
# expect CODE PATTERN OUTPUT -- command...: exit code, a stderr excerpt, and no OUTPUT afterwards.
expect() {
  local code=$1 pattern=$2 output=$3
  shift 4
  set +e
  "$@" > /dev/null 2> "$dir/err.txt"
  local rc=$?
  set -e
  [ "$rc" -eq "$code" ] || fail "$* exited $rc, expected $code: $(cat "$dir/err.txt")"
  grep -q -- "$pattern" "$dir/err.txt" || fail "$*: no '$pattern' in: $(cat "$dir/err.txt")"
  [ ! -e "$output" ] || fail "$*: left $output"
  [ "$(find "$dir" -name '.*tmp-*' | wc -l)" -eq 0 ] || fail "$*: left a temporary"
  echo "ok ($rc): $(head -c 160 "$dir/err.txt" | head -1)"
}
scene() {  # scene FILE WIDTH HEIGHT
  cat > "$1" <<SCENE
LookAt 0 1 -4  0 0.5 0  0 1 0
Camera "perspective" "float fov" 50
Film "rgb" "integer xresolution" $2 "integer yresolution" $3
Sampler "independent" "integer pixelsamples" 4
WorldBegin
LightSource "infinite" "rgb L" [0.5 0.5 0.5]
Shape "trianglemesh" "point3 P" [-5 0 -5  5 0 -5  5 0 5  -5 0 5] "integer indices" [0 1 2 0 2 3]
SCENE
}
scene "$dir/small.pbrt" 8 6
scene "$dir/huge.pbrt" 100000 100000
out=$dir/out.exr

expect 1 "spp: Value 0 not in range 1 to 2147483647" "$out" -- "$render" "$dir/small.pbrt" --outfile "$out" --spp 0
expect 1 "spp: Value -4 not in range 1 to 2147483647" "$out" -- "$render" "$dir/small.pbrt" --outfile "$out" --spp -4
sed 's/"integer pixelsamples" 4/"integer pixelsamples" 0/' "$dir/small.pbrt" > "$dir/zero.pbrt"
expect 2 "zero.pbrt:4:" "$out" -- "$render" "$dir/zero.pbrt" --outfile "$out" --quiet
expect 2 "the film of 100000x100000 pixels .* would bring the render to about 969 GiB" "$out" \
  -- "$render" "$dir/huge.pbrt" --outfile "$out" --quiet
expect 2 "the film of 100000x100000 pixels .*more than the memory limit of 100 GiB" "$out" \
  -- "$render" "$dir/huge.pbrt" --outfile "$out" --quiet --max-memory 100G
expect 2 "small.pbrt:7:1: Shape \"trianglemesh\" would bring the render to about 512 B" "$out" \
  -- "$render" "$dir/small.pbrt" --outfile "$out" --quiet --max-memory 100
expect 1 "checkpoint-interval and --resume need an .exr output" "$dir/out.png" \
  -- "$render" "$dir/small.pbrt" --outfile "$dir/out.png" --quiet --checkpoint-interval 5
expect 1 "max-memory must be a positive size" "$out" \
  -- "$render" "$dir/small.pbrt" --outfile "$out" --quiet --max-memory lots

# A grid whose size (OpenVDB's file_mem_bytes) exceeds the limit, refused before it is read.
"$voxelize" "$mesh" -o "$dir/field.vdb" --resolution 48 --quiet > /dev/null
cat > "$dir/volume.pbrt" <<SCENE
LookAt 0 1 -4  0 0.5 0  0 1 0
Camera "perspective" "float fov" 50
Film "rgb" "integer xresolution" 8 "integer yresolution" 6
WorldBegin
Material "dielectric"
AreaLightSource "volume" "string filename" "field.vdb" "string grid" "emission"
Shape "trianglemesh" "point3 P" [0 0 0  1 0 0  0 1 0  0 0 1] "integer indices" [0 2 1  0 1 3  0 3 2  1 2 3]
SCENE
expect 2 "volume.pbrt:6:26: the grid 'emission' of .*field.vdb would bring the render to about" \
  "$out" -- "$render" "$dir/volume.pbrt" --outfile "$out" --quiet --max-memory 20K

# molten-voxelize: a voxel size that needs more memory than the machine has (1e-5 on a mesh about
# 1 unit across: ~10^10 band voxels), refused before OpenVDB's meshToVolume starts.
expect 2 "voxel size 0.000010 would need about .* more than the memory limit of" "$dir/fine.vdb" \
  -- "$voxelize" "$mesh" -o "$dir/fine.vdb" --voxel-size 1e-5 --quiet
expect 2 "would need about .* more than the memory limit of 64 MiB" "$dir/fine.vdb" \
  -- "$voxelize" "$mesh" -o "$dir/fine.vdb" --resolution 2000 --quiet --max-memory 64M
expect 2 "more than 2^30 voxels across" "$dir/fine.vdb" \
  -- "$voxelize" "$mesh" -o "$dir/fine.vdb" --voxel-size 1e-12 --quiet
echo "test_sizes_cli: ok"
