#!/usr/bin/env bash
# Installs the Debian 12 packages molten needs, only those that are missing. Idempotent; works as
# root or through sudo. Usage: scripts/install-deps.sh [--with-charts]
set -euo pipefail

usage() {
  cat <<'USAGE'
Usage: scripts/install-deps.sh [--help]

Installs, from Debian's archive, every package molten needs to build, test, benchmark and chart:
compilers and CMake, OpenVDB (with libboost-iostreams-dev, without which Debian's FindOpenVDB
fails), OpenMesh, Embree, OpenEXR, Imath, TBB, CLI11, GoogleTest, Google Benchmark, libpng, and
Python 3 with numpy, matplotlib and pyopenvdb for the charts and baselines, and Slurm with munge
for the cluster tests. Packages already installed are left alone; nothing is installed when
nothing is missing.
USAGE
}

case "${1:-}" in
  -h|--help) usage; exit 0 ;;
  "") ;;
  *) echo "install-deps.sh: unknown argument '$1' (see --help)" >&2; exit 1 ;;
esac

packages=(
  build-essential cmake ninja-build ccache pkg-config
  libopenvdb-dev libboost-iostreams-dev libopenmesh-dev libembree-dev clang libclang-rt-14-dev
  libopenexr-dev libimath-dev libtbb-dev libcli11-dev
  libgtest-dev libgmock-dev libbenchmark-dev libpng-dev
  python3 python3-numpy python3-matplotlib python3-openvdb
  slurm-wlm munge
)

missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

if [ ${#missing[@]} -eq 0 ]; then
  echo "install-deps: all ${#packages[@]} packages already installed"
  exit 0
fi

if [ "$(id -u)" -eq 0 ]; then
  sudo=()
elif command -v sudo >/dev/null 2>&1; then
  sudo=(sudo)
else
  echo "install-deps: need root or sudo to install: ${missing[*]}" >&2
  exit 1
fi

echo "install-deps: installing ${missing[*]}"
export DEBIAN_FRONTEND=noninteractive
"${sudo[@]}" apt-get update -q
"${sudo[@]}" apt-get install -y -q --no-install-recommends "${missing[@]}"
