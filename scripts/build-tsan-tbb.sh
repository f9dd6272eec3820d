#!/usr/bin/env bash
# Builds oneTBB from Debian's own source package (onetbb, the version of the installed
# libtbb-dev) with ThreadSanitizer into build/tsan-tbb/install, for the `tsan` preset.
# Debian's libtbb.so is not instrumented, so TSan cannot see TBB hand a task to another thread
# and reports races on every stolen task; with this library it sees every hand-over.
# The source comes through `apt-get source`: when the machine's apt sources have no source
# entries, the script adds deb-src to the existing entries of this Debian release (needs root
# or sudo) and runs apt-get update. Only libtbb is built (no tbbmalloc, tests or examples:
# ~40 s of CPU). Does nothing when the library is already there. Usage: scripts/build-tsan-tbb.sh
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
if [ "${1:-}" = "--help" ] || [ "${1:-}" = "-h" ]; then
  sed -n '2,9p' "$0" | sed 's/^# \{0,1\}//'
  exit 0
fi
out=$here/build/tsan-tbb
install=$out/install
if [ -f "$install/lib/cmake/TBB/TBBConfig.cmake" ]; then
  echo "build-tsan-tbb: $install is already built"
  exit 0
fi
if ! version=$(dpkg-query -W -f='${source:Version}' libtbb-dev 2>/dev/null); then
  echo "build-tsan-tbb: libtbb-dev is not installed (run scripts/install-deps.sh)" >&2
  exit 1
fi

as_root=()
if [ "$(id -u)" -ne 0 ]; then
  as_root=(sudo)
fi

# Adds deb-src to every apt source entry of this release (its codename, or codename-updates,
# -security...), in deb822 .sources files (to the Types field) and in one-line .list files (a
# deb-src line next to each deb line); entries of other suites (third-party archives) are left
# alone, so that apt-get update does not ask them for source indices they may not have.
enable_source_entries() {
  local codename file edited
  codename=$(. /etc/os-release && echo "$VERSION_CODENAME")
  edited=$(mktemp)
  for file in /etc/apt/sources.list.d/*.sources; do
    [ -f "$file" ] || continue
    awk -v codename="$codename" '
      function ofRelease(suites,   words, i) {
        split(suites, words, /[ \t]+/)
        for (i in words)
          if (words[i] == codename || index(words[i], codename "-") == 1) return 1
        return 0
      }
      function flush(   i, types, suites, disabled) {
        for (i = 1; i <= n; i++) {
          if (stanza[i] ~ /^Types:/) types = i
          if (stanza[i] ~ /^Suites:/) suites = stanza[i]
          if (stanza[i] ~ /^Enabled:[ \t]*no/) disabled = 1
        }
        if (types && !disabled && ofRelease(suites) && stanza[types] !~ /deb-src/)
          stanza[types] = stanza[types] " deb-src"
        for (i = 1; i <= n; i++) print stanza[i]
        n = 0
      }
      /^[ \t]*$/ { flush(); print; next }
      { stanza[++n] = $0 }
      END { flush() }
    ' "$file" > "$edited"
    cmp -s "$file" "$edited" || "${as_root[@]}" cp "$edited" "$file"
  done
  for file in /etc/apt/sources.list /etc/apt/sources.list.d/*.list; do
    [ -f "$file" ] || continue
    awk -v codename="$codename" '
      function normalised(line) { gsub(/[ \t]+/, " ", line); sub(/^ /, "", line); return line }
      { print }
      $1 == "deb-src" { present[normalised($0)] = 1 }
      $1 == "deb" {
        entry = $0
        sub(/^[ \t]*deb[ \t]+/, "", entry)
        fields = entry
        sub(/^\[[^]]*\][ \t]*/, "", fields)
        split(fields, field, /[ \t]+/)
        if (field[2] == codename || index(field[2], codename "-") == 1)
          wanted[++n] = "deb-src " entry
      }
      END { for (i = 1; i <= n; i++) if (!(normalised(wanted[i]) in present)) print wanted[i] }
    ' "$file" > "$edited"
    cmp -s "$file" "$edited" || "${as_root[@]}" cp "$edited" "$file"
  done
  rm -f "$edited"
}

mkdir -p "$out"
cd "$out"
if ! apt-cache showsrc --only-source onetbb 2>/dev/null | grep -qxF "Version: $version"; then
  echo "build-tsan-tbb: enabling apt source entries to fetch onetbb $version"
  enable_source_entries
  "${as_root[@]}" apt-get update -q > apt-update.log 2>&1 || {
    tail -n 20 apt-update.log >&2
    echo "build-tsan-tbb: apt-get update failed (log: $out/apt-update.log)" >&2
    exit 1
  }
fi
# apt-get checks every file of the source package against the hashes of the signed Sources index.
apt-get source --download-only -q "onetbb=$version" > apt-source.log 2>&1 || {
  tail -n 20 apt-source.log >&2
  echo "build-tsan-tbb: apt-get source onetbb=$version failed (log: $out/apt-source.log)" >&2
  exit 1
}
dsc=onetbb_${version#*:}.dsc
# The upstream tarball and the SHA-256 that the .dsc lists for it, checked again here so that a
# tarball left over from an earlier download cannot slip through.
read -r sha256 tarball < <(awk '/^Checksums-Sha256:/ { listed = 1; next }
  /^[^ ]/ { listed = 0 }
  listed && $3 ~ /\.orig\.tar\./ { print $1, $3; exit }' "$dsc")
if [ -z "${tarball:-}" ]; then
  echo "build-tsan-tbb: $out/$dsc lists no SHA-256 for an .orig.tar tarball" >&2
  exit 2
fi
if ! echo "$sha256  $tarball" | sha256sum --check --status; then
  echo "build-tsan-tbb: $out/$tarball does not have the SHA-256 $sha256 that $dsc lists" >&2
  exit 2
fi
# The upstream source as it is: Debian's patches concern other architectures, its test suite and
# gcc's warning flags, none of which this clang build of libtbb uses.
rm -rf source build
mkdir source
tar xf "$tarball" -C source --strip-components=1
cmake -S source -B build -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DCMAKE_CXX_COMPILER=clang++ -DTBB_SANITIZE=thread \
  -DTBB_TEST=OFF -DTBB_EXAMPLES=OFF -DTBBMALLOC_BUILD=OFF -DTBB_STRICT=OFF \
  -DTBB_DISABLE_HWLOC_AUTOMATIC_SEARCH=ON -DCMAKE_INSTALL_PREFIX="$install" > build.log 2>&1 &&
  cmake --build build -j2 >> build.log 2>&1 && cmake --install build >> build.log 2>&1 || {
  tail -n 30 build.log >&2
  echo "build-tsan-tbb: building oneTBB failed (log: $out/build.log)" >&2
  exit 1
}
rm -rf source build
echo "build-tsan-tbb: built $install/lib/libtbb.so.12 with -fsanitize=thread"
