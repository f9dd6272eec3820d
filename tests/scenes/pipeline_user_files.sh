#!/usr/bin/env bash
# A new user's own files through scripts/pipeline.py (issue 18): --mesh takes OBJ, OFF and STL
# (converted to the scene's PLY by molten-mesh, --normals adds vertex normals), and --scene takes
# a user's scene whose .ply and .vdb already sit beside it: its own mesh is used, its grid is
# made again from it, and the files beside the scene are left as they were.
# Usage: pipeline_user_files.sh BUILD_DIR
set -euo pipefail
build=$1
src=$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
fail() {
  echo "pipeline_user_files: $*" >&2
  exit 1
}
pipeline() {
  /usr/bin/python3 "$src/scripts/pipeline.py" mesh --build "$build" --resolution 24 16 --spp 1 \
    --voxel-resolution 16 "$@"
}
"$build/apps/snail/molten-snail" -o "$dir/snail.obj" -o "$dir/snail.off" -o "$dir/snail.stl" \
  --triangles 2000 > /dev/null
for ext in obj off stl; do
  pipeline --mesh "$dir/snail.$ext" --out "$dir/out-$ext" > "$dir/stdout.txt" ||
    fail "--mesh snail.$ext: $(cat "$dir/stdout.txt")"
  grep -q "mesh: .*molten-mesh convert $dir/snail.$ext $dir/out-$ext/snail.ply" \
    "$dir/out-$ext/pipeline.log" || fail "snail.$ext was not converted: $(cat "$dir/out-$ext/pipeline.log")"
  test -s "$dir/out-$ext/snail.png" || fail "--mesh snail.$ext: no picture"
done
pipeline --mesh "$dir/snail.obj" --normals --out "$dir/out-normals" > /dev/null
grep -q "with area-weighted vertex normals" "$dir/out-normals/pipeline.log" || fail "no normals"
head -c 300 "$dir/out-normals/snail.ply" | grep -q "property float nx" || fail "PLY without nx"

# A user's scene with its mesh and a stale grid beside it.
mkdir "$dir/mine"
"$build/apps/snail/molten-snail" -o "$dir/mine/glass.ply" --triangles 2000 > /dev/null
echo "not a grid yet" > "$dir/mine/glow.vdb"
cat > "$dir/mine/my.pbrt" <<'SCENE'
LookAt 0 0.6 -3  0 0.3 0  0 1 0
Camera "perspective" "float fov" 40
Film "rgb" "integer xresolution" 24 "integer yresolution" 16
WorldBegin
LightSource "infinite" "rgb L" [0.1 0.1 0.1]
AttributeBegin
  Material "dielectric" "float eta" 1.5
  AreaLightSource "volume" "string filename" "glow.vdb" "rgb L" [1 0.5 0.2]
  Shape "plymesh" "string filename" "glass.ply"
AttributeEnd
SCENE
cp -r "$dir/mine" "$dir/mine-before"
pipeline --scene "$dir/mine/my.pbrt" --out "$dir/out-mine" > "$dir/stdout.txt" ||
  fail "--scene my.pbrt: $(cat "$dir/stdout.txt")"
diff -r "$dir/mine" "$dir/mine-before" > /dev/null || fail "the files beside my.pbrt were changed"
cmp -s "$dir/mine/glass.ply" "$dir/out-mine/glass.ply" || fail "the user's mesh was not used"
grep -q "voxelize: .*molten-voxelize $dir/out-mine/glass.ply -o $dir/out-mine/glow.vdb" \
  "$dir/out-mine/pipeline.log" || fail "glow.vdb was not made again"
grep -Eq '"volume_light_power": (0\.|[1-9])' "$dir/out-mine/my-stats.json" || fail "no light"
grep -q '"warnings": \[\]' "$dir/out-mine/my-stats.json" || fail "warnings: $(cat "$dir/out-mine/my-stats.json")"
test -s "$dir/out-mine/my.png"
echo "pipeline_user_files: ok"
