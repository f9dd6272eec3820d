#!/usr/bin/env bash
# README command (2): install what is missing, build everything, run the whole test suite.
# Usage: scripts/test.sh [--preset release|debug|ci] [extra ctest arguments...]
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
cd "$here"

preset=release
if [ "${1:-}" = "--help" ] || [ "${1:-}" = "-h" ]; then
  echo "Usage: scripts/test.sh [--preset release|debug|ci] [ctest arguments...]"
  echo "Installs missing Debian packages, configures with the CMake preset, builds, runs ctest."
  exit 0
fi
if [ "${1:-}" = "--preset" ]; then preset=$2; shift 2; fi

scripts/install-deps.sh
export MOLTEN_COMPILER_LAUNCHER=${MOLTEN_COMPILER_LAUNCHER:-$(command -v ccache || true)}
cmake --preset "$preset"
cmake --build --preset "$preset" -j "$(nproc)"
ctest --preset "$preset" -j "$(nproc)" "$@"
