#!/usr/bin/env bash
# landkit setup: installs the Debian 12 packages the project needs (skipping the apt call when
# all are present), then configures and builds landkit (Release) with all cores.
#
#   ./setup.sh                                   # packages + build into build/
#   ./setup.sh --build-dir build-asan -DLANDKIT_SANITIZE=ON -DLANDKIT_WERROR=ON
#
# Everything after the optional `--build-dir DIR` is passed to the cmake configure step.
# Idempotent; works from any current directory; needs root (or sudo) only to install packages.
set -euo pipefail

# Every Debian package the project needs: one list (later work appends here).
PACKAGES=(
  build-essential cmake pkg-config git
  libeigen3-dev liburdfdom-dev libyaml-cpp-dev libcli11-dev nlohmann-json3-dev
  libgtest-dev libbenchmark-dev libmujoco-dev
  coinor-libipopt-dev gnuplot-nox libode-dev libalglib-dev libsundials-dev libceres-dev
  liblcm-dev liblcm-bin libglib2.0-dev clang libclang-rt-14-dev
  openmpi-bin libopenmpi-dev
  liblapack-dev libmumps-seq-dev
  libtorch-dev
)

ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
BUILD_DIR="$ROOT/build"
if [[ $# -ge 2 && "$1" == "--build-dir" ]]; then
  BUILD_DIR="$2"
  [[ "$BUILD_DIR" == /* ]] || BUILD_DIR="$ROOT/$BUILD_DIR"  # relative to the source tree
  shift 2
fi

missing=()
for pkg in "${PACKAGES[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$pkg" 2>/dev/null | grep -q '^install ok installed$'; then
    missing+=("$pkg")
  fi
done

if ((${#missing[@]} > 0)); then
  echo "setup: installing ${#missing[@]} package(s): ${missing[*]}" >&2
  SUDO=()
  if [[ "$(id -u)" -ne 0 ]]; then
    if command -v sudo >/dev/null 2>&1; then
      SUDO=(sudo)
    else
      echo "setup: missing packages and not root (no sudo): ${missing[*]}" >&2
      exit 1
    fi
  fi
  export DEBIAN_FRONTEND=noninteractive
  "${SUDO[@]}" apt-get update
  "${SUDO[@]}" apt-get install -y --no-install-recommends "${missing[@]}"
else
  echo "setup: all ${#PACKAGES[@]} packages present" >&2
fi

cmake -S "$ROOT" -B "$BUILD_DIR" -DCMAKE_BUILD_TYPE=Release -DLANDKIT_MPI=ON "$@"
cmake --build "$BUILD_DIR" -j"$(nproc)"
