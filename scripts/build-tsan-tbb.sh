#!/usr/bin/env bash
# Builds oneTBB from Debian 12's own source package (onetbb 2021.8.0, the version of the
# installed libtbb-dev) with ThreadSanitizer into build/tsan-tbb/install, for the `tsan` preset.
# Debian's libtbb.so is not instrumented, so TSan cannot see TBB hand a task to another thread
# and reports races on every stolen task; with this library it sees every hand-over.
# Only libtbb is built (no tbbmalloc, tests or examples: ~40 s of CPU). Does nothing when the
# library is already there. Usage: scripts/build-tsan-tbb.sh
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
if [ "${1:-}" = "--help" ] || [ "${1:-}" = "-h" ]; then
  sed -n '2,7p' "$0" | sed 's/^# \{0,1\}//'
  exit 0
fi
out=$here/build/tsan-tbb
install=$out/install
if [ -f "$install/lib/cmake/TBB/TBBConfig.cmake" ]; then
  echo "build-tsan-tbb: $install is already built"
  exit 0
fi
version=2021.8.0
tarball=onetbb_$version.orig.tar.xz
# The SHA-256 that Debian's onetbb_2021.8.0-2+deb12u1.dsc lists for this tarball.
sha256=7e9111b8bb59c8800bf6d0b06afe7b0891937443d2dae1ee1101c8e2ede6a7ef
mkdir -p "$out"
cd "$out"
if ! echo "$sha256  $tarball" | sha256sum --check --status 2>/dev/null; then
  curl --fail --silent --show-error --location --retry 3 -o "$tarball.part" \
    "http://deb.debian.org/debian/pool/main/o/onetbb/$tarball"
  if ! echo "$sha256  $tarball.part" | sha256sum --check --status; then
    echo "build-tsan-tbb: $out/$tarball.part does not have the SHA-256 Debian lists for it" >&2
    exit 2
  fi
  mv "$tarball.part" "$tarball"
fi
rm -rf "oneTBB-$version" build
tar xf "$tarball"
cmake -S "oneTBB-$version" -B build -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DCMAKE_CXX_COMPILER=clang++ -DTBB_SANITIZE=thread \
  -DTBB_TEST=OFF -DTBB_EXAMPLES=OFF -DTBBMALLOC_BUILD=OFF -DTBB_STRICT=OFF \
  -DTBB_DISABLE_HWLOC_AUTOMATIC_SEARCH=ON -DCMAKE_INSTALL_PREFIX="$install" > build.log 2>&1 &&
  cmake --build build -j2 >> build.log 2>&1 && cmake --install build >> build.log 2>&1 || {
  tail -n 30 build.log >&2
  echo "build-tsan-tbb: building oneTBB failed (log: $out/build.log)" >&2
  exit 1
}
rm -rf "oneTBB-$version" build
echo "build-tsan-tbb: built $install/lib/libtbb.so.12 with -fsanitize=thread"
