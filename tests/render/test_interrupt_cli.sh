#!/usr/bin/env bash
# End-to-end interruption tests of molten-render as a process (docs/BAD_INPUTS.md, issue 8):
#   sigint | sigterm  the signal mid-render writes a partial image and exits 130 | 143; --resume
#                     completes it equal to the uninterrupted render (max abs difference <= 1e-6)
#   kill9             kill -9 at moments during a checkpointed render: the output is always
#                     absent or a valid resumable EXR (never partial), and resuming it is exact
#   twice             two SIGINTs 10 ms apart: exit 130, a valid output, no temporary left (the
#                     first usually finishes first; test_core's InterruptDeathTest covers the
#                     second signal's path itself)
#   setup             SIGINT and SIGTERM during the set-up of a VolumeLight scene (the per-face
#                     power estimate) over a complete EXR: the run ends within 2 s, exit 130 |
#                     143, the EXR is unchanged byte for byte, no light cache is written (issue 18)
#   protect           a partial image never replaces a complete one or another scene's: the
#                     checkpoints and the interrupted image go to OUT.partial.exr beside a
#                     complete OUT (and resume from there), and nowhere when that holds another
#                     scene's partial image
# Usage: test_interrupt_cli.sh <molten-render> <molten-imgtool> <mode> [<molten-voxelize> <mesh>]
set -euo pipefail
render=$1
imgtool=$2
mode=$3
voxelize=${4:-}
mesh=${5:-}
dir=$(mktemp -d)
pid=
cleanup() {
  [ -n "$pid" ] && kill -9 "$pid" 2> /dev/null || true
  rm -rf "$dir"
}
trap cleanup EXIT
fail() {
  echo "test_interrupt_cli $mode: $*" >&2
  exit 1
}
# About 2.8 s on one idle core (more under load): rough glass and metal on a floor, 2048 spp. The
# signals below come up to 0.6 s after a render starts: at 256 spp (0.36 s) a fast machine finished
# first.
cat > "$dir/scene.pbrt" <<'SCENE'
LookAt 0.3 1.2 -4  0 0.4 0  0 1 0
Camera "perspective" "float fov" 45
Film "rgb" "integer xresolution" 64 "integer yresolution" 48
Sampler "paddedsobol" "integer pixelsamples" 2048
Integrator "path" "integer maxdepth" 8
WorldBegin
LightSource "infinite" "rgb L" [0.5 0.6 0.7]
LightSource "distant" "point3 from" [1 3 -2] "point3 to" [0 0 0] "rgb L" [2 1.8 1.5]
Material "dielectric" "float roughness" 0.1
Shape "sphere" "float radius" 0.4
AttributeBegin
  Material "conductor" "rgb reflectance" [0.9 0.6 0.3] "float roughness" 0.2
  Translate 0.9 0 0.5
  Shape "sphere" "float radius" 0.4
AttributeEnd
Material "diffuse" "rgb reflectance" [0.6 0.6 0.5]
Shape "bilinearmesh" "point3 P" [-4 -0.4 -4  4 -0.4 -4  -4 -0.4 4  4 -0.4 4] "integer indices" [0 1 2 3]
SCENE
scene=$dir/scene.pbrt
out=$dir/out.exr

# Starts a checkpointed render in the background and waits for its first checkpoint.
start_render() {
  "$render" "$scene" --outfile "$out" --nthreads 1 --quiet --checkpoint-interval "$1" \
    2> "$dir/stderr.txt" &
  pid=$!
  for _ in $(seq 400); do
    [ -e "$out" ] && return 0
    sleep 0.01
  done
  fail "no checkpoint appeared"
}

# The output is a partial image: status partial and a per-pixel samples channel.
expect_partial() {
  "$imgtool" stats "$out" > "$dir/stats.txt" || fail "$out is not a readable EXR"
  grep -q "molten:status: partial" "$dir/stats.txt" || fail "not a partial image: $(cat "$dir/stats.txt")"
  grep -q "^samples " "$dir/stats.txt" || fail "no samples channel"
}

resume_and_compare() {
  "$render" "$scene" --outfile "$dir/reference.exr" --nthreads 2 --quiet
  "$render" "$scene" --resume "$out" --outfile "$out" --nthreads 2 --quiet
  "$imgtool" stats "$out" | grep -q "molten:status: complete" || fail "resumed image not complete"
  "$imgtool" diff "$out" "$dir/reference.exr" --metric max --fail-above 1e-6 > "$dir/diff.txt" ||
    fail "resumed image differs: $(cat "$dir/diff.txt")"
  echo "$mode: resumed = uninterrupted, $(grep max_abs "$dir/diff.txt")"
}

# Sends signal $1 (INT or TERM) to the render started in the background; its exit code in rc.
signal_and_wait() {
  kill -s "$1" "$pid" 2> /dev/null || fail "the render ended before SIG$1: $(cat "$dir/stderr.txt")"
  set +e
  wait "$pid"
  rc=$?
  set -e
  pid=
}

no_leftovers() {
  leftovers=$(find "$dir" -name '.*tmp-*' | wc -l)
  [ "$leftovers" -eq 0 ] || fail "temporary files left: $(ls -A "$dir")"
}

case "$mode" in
  sigint | sigterm)
    signal=INT expected=130
    [ "$mode" = sigterm ] && signal=TERM expected=143
    start_render 0.1
    sleep 0.1
    signal_and_wait "$signal"
    [ "$rc" -eq "$expected" ] || fail "exit code $rc, expected $expected: $(cat "$dir/stderr.txt")"
    grep -q "interrupted by SIG$signal: wrote the partial image $out" "$dir/stderr.txt" ||
      fail "message: $(cat "$dir/stderr.txt")"
    grep -q -- "--resume $out" "$dir/stderr.txt" || fail "no resume hint"
    expect_partial
    no_leftovers
    resume_and_compare
    ;;
  kill9)
    # Kills at fixed moments (before or during loading, or rendering), then during checkpoints;
    # after each, the output is absent or a valid image.
    check_after_kill() {
      kill -9 "$pid"
      wait "$pid" 2> /dev/null || true
      pid=
      if [ -e "$out" ]; then
        "$imgtool" stats "$out" > /dev/null || fail "after kill -9 ($1): $out is corrupt"
      fi
      # A temporary may remain (nothing can remove it after kill -9); it never replaced the output.
      find "$dir" -name '.*tmp-*' -delete
    }
    for delay in 0.05 0.3; do
      rm -f "$out"
      "$render" "$scene" --outfile "$out" --nthreads 1 --quiet --checkpoint-interval 0.02 &
      pid=$!
      sleep "$delay"
      check_after_kill "at ${delay}s"
    done
    for delay in 0.01 0.1 0.15; do
      rm -f "$out"
      start_render 0.02
      sleep "$delay"
      check_after_kill "${delay}s after the first checkpoint"
    done
    [ -e "$out" ] || fail "no output left by the last run"
    expect_partial
    resume_and_compare
    ;;
  twice)
    start_render 0.1
    kill -s INT "$pid"
    sleep 0.01
    kill -s INT "$pid" 2> /dev/null || true  # (unless the first already let it finish)
    set +e
    wait "$pid"
    rc=$?
    set -e
    pid=
    [ "$rc" -eq 130 ] || fail "exit code $rc, expected 130"
    # The checkpoint stays valid; no temporary is left even if a write was in progress.
    "$imgtool" stats "$out" > /dev/null || fail "$out is corrupt"
    no_leftovers
    echo "twice: exit 130, checkpoint valid, no temporary left"
    ;;
  setup)
    # The glowing snail (10K faces) with enough power samples for a set-up of many seconds.
    "$voxelize" "$mesh" -o "$dir/glow.vdb" --resolution 24 --quiet > /dev/null
    volume_scene() {  # powersamples
      cat <<VOLUME
LookAt 0 2 -6  0 0.5 0  0 1 0
Camera "perspective" "float fov" 35
Film "rgb" "integer xresolution" 32 "integer yresolution" 24
Sampler "paddedsobol" "integer pixelsamples" 4
WorldBegin
AttributeBegin
  Material "dielectric" "float eta" 1.5
  AreaLightSource "volume" "string filename" "glow.vdb" "rgb L" [1 0.5 0.2]
                  "integer powersamples" $1
  Shape "plymesh" "string filename" "$mesh"
AttributeEnd
VOLUME
    }
    volume_scene 2 > "$dir/quick.pbrt"
    volume_scene 8192 > "$dir/slow.pbrt"
    "$render" "$dir/quick.pbrt" --outfile "$dir/keep.exr" --quiet
    "$imgtool" stats "$dir/keep.exr" | grep -q "molten:status: complete" || fail "keep.exr not complete"
    cp "$dir/keep.exr" "$dir/keep-before.exr"
    for signal in INT TERM; do
      expected=130
      [ "$signal" = TERM ] && expected=143
      "$render" "$dir/slow.pbrt" --outfile "$dir/keep.exr" --light-cache "$dir/light.cache" \
        --nthreads 2 2> "$dir/stderr.txt" &
      pid=$!
      sleep 1.5
      kill -0 "$pid" 2> /dev/null || fail "SIG$signal: the set-up ended before the signal"
      sent=$EPOCHREALTIME
      signal_and_wait "$signal"
      took=$(awk -v a="$sent" -v b="$EPOCHREALTIME" 'BEGIN { printf "%.2f", b - a }')
      [ "$rc" -eq "$expected" ] || fail "SIG$signal: exit code $rc, expected $expected: $(cat "$dir/stderr.txt")"
      grep -q "interrupted by SIG$signal while estimating the per-face light power; nothing was written" \
        "$dir/stderr.txt" || fail "SIG$signal: message: $(cat "$dir/stderr.txt")"
      cmp -s "$dir/keep.exr" "$dir/keep-before.exr" || fail "SIG$signal: keep.exr was changed"
      [ ! -e "$dir/light.cache" ] || fail "SIG$signal: a light cache was written"
      no_leftovers
      echo "setup: SIG$signal ended the set-up after $took s, exit $rc, keep.exr unchanged"
      awk -v t="$took" 'BEGIN { exit !(t < 2) }' || fail "SIG$signal: took $took s to stop"
    done
    ;;
  protect)
    "$render" "$scene" --outfile "$out" --spp 4 --quiet
    cp "$out" "$dir/complete.exr"
    partial=$dir/out.partial.exr
    # Checkpoints and the interrupted image go beside the complete image.
    "$render" "$scene" --outfile "$out" --nthreads 1 --checkpoint-interval 0.1 2> "$dir/stderr.txt" &
    pid=$!
    for _ in $(seq 400); do
      [ -e "$partial" ] && break
      sleep 0.01
    done
    [ -e "$partial" ] || fail "no checkpoint beside the complete image: $(cat "$dir/stderr.txt")"
    signal_and_wait INT
    [ "$rc" -eq 130 ] || fail "exit code $rc: $(cat "$dir/stderr.txt")"
    cmp -s "$out" "$dir/complete.exr" || fail "the complete image was replaced"
    grep -q "kept $out (it holds a complete image); wrote the partial image $partial" "$dir/stderr.txt" ||
      fail "message: $(cat "$dir/stderr.txt")"
    "$imgtool" stats "$partial" | grep -q "molten:status: partial" || fail "$partial is not partial"
    # Another scene's render keeps both: the complete image and the first scene's partial one.
    cp "$partial" "$dir/partial-before.exr"
    sed 's/^LookAt 0.3 /LookAt 0.35 /' "$scene" > "$dir/other.pbrt"
    ! cmp -s "$scene" "$dir/other.pbrt" || fail "the other scene is the same"
    "$render" "$dir/other.pbrt" --outfile "$out" --nthreads 1 --checkpoint-interval 0.05 \
      2> "$dir/stderr.txt" &
    pid=$!
    sleep 0.5
    signal_and_wait INT
    [ "$rc" -eq 130 ] || fail "other scene: exit code $rc: $(cat "$dir/stderr.txt")"
    cmp -s "$out" "$dir/complete.exr" || fail "other scene: the complete image was replaced"
    cmp -s "$partial" "$dir/partial-before.exr" || fail "other scene: the partial image was replaced"
    grep -q "the partial image (.* samples in every pixel) was not written\|nothing was written" \
      "$dir/stderr.txt" ||
      fail "other scene: message: $(cat "$dir/stderr.txt")"
    no_leftovers
    # The kept partial image resumes to the uninterrupted render.
    "$render" "$scene" --outfile "$dir/reference.exr" --nthreads 2 --quiet
    "$render" "$scene" --resume "$partial" --outfile "$partial" --nthreads 2 --quiet
    "$imgtool" diff "$partial" "$dir/reference.exr" --metric max --fail-above 1e-6 > "$dir/diff.txt" ||
      fail "resumed image differs: $(cat "$dir/diff.txt")"
    echo "protect: complete and other scene's images kept, $(grep max_abs "$dir/diff.txt") after resume"
    ;;
  *)
    fail "unknown mode"
    ;;
esac
