#!/usr/bin/env bash
# The pipeline stops at the first failing step with its exit code, names the step and the log,
# and renders nothing after it; a scene without the Film resolution to rewrite is refused.
# Usage: pipeline_failures.sh BUILD_DIR
set -euo pipefail
build=$1
src=$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
printf 'i,j,k,emission\n0,0,0,1\n0,0,x,2\n' > "$dir/bad.csv"
set +e
/usr/bin/python3 "$src/scripts/pipeline.py" csv --build "$build" --out "$dir/out" --csv "$dir/bad.csv" \
  > "$dir/stdout.txt" 2> "$dir/stderr.txt"
rc=$?
set -e
test "$rc" -eq 2 || { echo "expected exit 2 from molten-csv2vdb, got $rc"; exit 1; }
grep -q "step 'csv2vdb' failed with exit code 2" "$dir/stderr.txt" "$dir/out/pipeline.log"
grep -q "bad.csv:3:" "$dir/stderr.txt"   # the tool's own file:line message is shown
test ! -e "$dir/out/sphere-grid.exr" && ! grep -q "render:" "$dir/out/pipeline.log"
# --resolution needs the Film's resolution parameters.
printf 'Film "rgb"\nWorldBegin\n' > "$dir/nofilm.pbrt"
set +e
/usr/bin/python3 "$src/scripts/pipeline.py" csv --build "$build" --out "$dir/out2" --scene "$dir/nofilm.pbrt" \
  --resolution 8 8 2> "$dir/stderr2.txt"
rc=$?
set -e
test "$rc" -ne 0 && grep -q 'expected one "integer xresolution"' "$dir/stderr2.txt"
echo "pipeline_failures: ok"
