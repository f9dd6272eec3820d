#!/usr/bin/env bash
# Builds the libFuzzer targets (clang, AddressSanitizer + UBSan) and runs each for a fixed time.
# Fails on any crash, hang (> 2 s for one input), leak or sanitizer report; a failing input is
# left in build/fuzz/findings/ to be kept as a regression test.
# Usage: scripts/fuzz.sh [SECONDS_PER_TARGET]   (default 60)
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
cd "$here"
if [ "${1:-}" = "--help" ] || [ "${1:-}" = "-h" ]; then
  sed -n '2,5p' "$0" | sed 's/^# \{0,1\}//'
  exit 0
fi
seconds=${1:-60}
export MOLTEN_COMPILER_LAUNCHER=${MOLTEN_COMPILER_LAUNCHER:-$(command -v ccache || true)}
cmake --preset fuzz >/dev/null
cmake --build --preset fuzz --target fuzz_csv_import

out=build/fuzz
mkdir -p "$out/findings"
# Seed corpus: the project's own seeds plus every bundled and shared CSV, each behind an
# option byte of 0 (auto layout, strict).
corpus="$out/corpus/csv"
rm -rf "$corpus" && mkdir -p "$corpus"
cp fuzz/corpus/csv/* "$corpus/"
for f in data/grids/*.csv ../shared/data/csv/*.csv ../shared/data/csv/*.txt; do
  [ -f "$f" ] || continue
  { printf '\0'; head -c 65536 "$f"; } > "$corpus/seed-$(basename "$f")"
done
# Regression inputs that once failed stay in the corpus for ever.
[ -d fuzz/regressions/csv ] && cp fuzz/regressions/csv/* "$corpus/" 2>/dev/null || true

echo "fuzz: fuzz_csv_import for ${seconds}s"
"$out/fuzz/fuzz_csv_import" "$corpus" -max_total_time="$seconds" -timeout=2 -rss_limit_mb=2048 \
  -seed=1 -artifact_prefix="$out/findings/csv-" -print_final_stats=1 2>&1 | tail -n 25
