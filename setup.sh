#!/usr/bin/env bash
# radiopt set-up: installs the Debian packages the build needs (when missing),
# configures and builds with Ninja, then runs what was asked for.
#
#   ./setup.sh run    set up, then optimise the lighting of the bundled default scene
#   ./setup.sh test   set up, then run every test (unit, tool, install)
#   ./setup.sh build  set up only
#
# Environment: RADIOPT_BUILD_DIR (default build/release), RADIOPT_JOBS.
set -euo pipefail

here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
cd "$here"
mode="${1:-build}"
build_dir="${RADIOPT_BUILD_DIR:-$here/build/release}"
jobs="${RADIOPT_JOBS:-$(nproc)}"

# Debian 12 packages; every one is named in third_party_notes/.
packages=(
  cmake ninja-build g++ pkg-config
  libeigen3-dev libceres-dev libgoogle-glog-dev libgflags-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  libtinygltf-dev libembree-dev libstb-dev nlohmann-json3-dev
  gnuplot-nox
)

install_missing_packages() {
  local missing=()
  for p in "${packages[@]}"; do
    if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
      missing+=("$p")
    fi
  done
  [ ${#missing[@]} -eq 0 ] && return 0
  echo "setup: installing ${missing[*]}" >&2
  local sudo=""
  if [ "$(id -u)" -ne 0 ]; then
    if command -v sudo >/dev/null; then sudo="sudo"; else
      echo "setup: missing packages (${missing[*]}) and not root; install them and re-run" >&2
      exit 1
    fi
  fi
  export DEBIAN_FRONTEND=noninteractive
  $sudo apt-get update -qq >/dev/null
  $sudo apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
}

configure_and_build() {
  local dir="$1"; shift
  if [ ! -f "$dir/build.ninja" ]; then
    cmake -S "$here" -B "$dir" -G Ninja -DCMAKE_BUILD_TYPE=Release "$@" >/dev/null
  fi
  cmake --build "$dir" -j "$jobs"
}

install_missing_packages
configure_and_build "$build_dir"

case "$mode" in
  build) ;;
  run)
    "$build_dir/tools/radiopt_scene_info" --scene="$here/testdata/default/conference_room.gltf"
    "$build_dir/tools/radiopt_optimize" --scene="$here/testdata/default/conference_room.gltf" \
      --goals="$here/testdata/goals/default.json" --out="$here/out/optimize"
    ;;
  test)
    ctest --test-dir "$build_dir" --output-on-failure -j "$jobs"
    # The installed package must serve another CMake project.
    prefix="$(mktemp -d)"
    trap 'rm -rf "$prefix"' EXIT
    cmake --install "$build_dir" --prefix "$prefix/install" >/dev/null
    cmake -S "$here/tests/consumer" -B "$prefix/consumer" -G Ninja \
      -DCMAKE_PREFIX_PATH="$prefix/install" >/dev/null
    cmake --build "$prefix/consumer" >/dev/null
    "$prefix/consumer/radiopt_consumer" "$here/testdata/analytic/parallel_squares.gltf"
    echo "install test: 1 passed, 0 failed"
    ;;
  *)
    echo "usage: ./setup.sh run|test|build" >&2
    exit 2
    ;;
esac
