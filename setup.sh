#!/usr/bin/env bash
# radiopt set-up: installs the Debian packages the build needs (when missing),
# configures and builds with Ninja, then runs what was asked for.
#
#   ./setup.sh run    set up, then optimise the lighting of the bundled default scene
#   ./setup.sh test   set up, then run every test (unit, tool, install), then
#                     the hardening phase (README "Hardening"): the test suite
#                     again built with clang + ASan/UBSan in build/sanitize
#                     (but for the long runs in tests/hardening_skip.txt), and
#                     each fuzz target for a bounded time
#   ./setup.sh build  set up only
#   (run and test also install the studio page's npm packages: web/, npm ci)
#
# Environment: RADIOPT_BUILD_DIR (default build/release), RADIOPT_JOBS,
# RADIOPT_UNITY_BUILD (default ON: unity batches; OFF for a tree to edit in),
# RADIOPT_SANITIZE_DIR (default build/sanitize), RADIOPT_FUZZ_SECONDS (per
# fuzz target, default 60; 0 replays the corpus only), RADIOPT_FUZZ_SEED
# (libFuzzer's -seed, default 1 so that a run repeats exactly what an
# earlier run on the same commit did; 0 = a random seed), RADIOPT_HARDENING=0
# (test mode without the hardening phase, for quick local runs only).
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
  gnuplot-nox libcpp-httplib-dev
)
# Only the test mode's hardening phase needs these: clang with its sanitizer
# and libFuzzer runtimes, and llvm-symbolizer for readable stack traces.
hardening_packages=(clang libclang-rt-14-dev llvm-14)
hardening="${RADIOPT_HARDENING:-1}"
sanitize_dir="${RADIOPT_SANITIZE_DIR:-$here/build/sanitize}"
fuzz_seconds="${RADIOPT_FUZZ_SECONDS:-60}"
fuzz_seed="${RADIOPT_FUZZ_SEED:-1}"
if [ "$mode" = test ] && [ "$hardening" != 0 ]; then
  packages+=("${hardening_packages[@]}")
fi
# The studio's page (web/) needs npm for its packages; its browser test needs
# Debian's Chromium (puppeteer-core drives it and downloads nothing).
if ! command -v npm >/dev/null; then packages+=(nodejs npm); fi
if [ "$mode" = test ]; then packages+=(chromium); fi
# The test command checks formatting (ctest house_rules_format) with
# Debian 12's clang-format, version 14: another version formats differently.
if [ "$mode" = test ]; then packages+=(clang-format); fi
# The test mode's single-node Slurm cluster (tests/slurm/slurm_cluster_test.sh)
# runs a batch through these daemons.
# The Kubernetes job test (tests/k8s/k8s_job_test.py) parses the YAML with
# these (Debian's Python, /usr/bin/python3).
cluster_test_packages=(slurm-wlm munge python3-yaml python3-kubernetes)
if [ "$mode" = test ]; then
  packages+=("${cluster_test_packages[@]}")
fi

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

# Both trees compile in unity batches (RADIOPT_UNITY_BUILD, CMakeLists.txt):
# the sanitizer tree about a third faster on a fresh clone (README
# "Hardening"; the Release tree was not timed apart).
# RADIOPT_UNITY_BUILD=OFF configures a fresh tree file by file (for editing).
unity="${RADIOPT_UNITY_BUILD:-ON}"

configure_and_build() {
  local dir="$1"; shift
  if [ ! -f "$dir/build.ninja" ]; then
    cmake -S "$here" -B "$dir" -G Ninja -DCMAKE_BUILD_TYPE=Release -DRADIOPT_UNITY_BUILD="$unity" "$@" >/dev/null
  fi
  cmake --build "$dir" -j "$jobs"
}

# The sanitizer tree: ASan + UBSan on every library, tool and test (no
# benchmarks), -O2 with line tables only (file:line stack traces, inlined
# frames included; assertions stay on; -O2 compiles within ~7 % of -O1's
# time and ran a sanitized gradient test in 30 s of CPU instead of 36 s:
# Eigen's small-vector code gets inlined), clang so that the libFuzzer targets build in the same tree from
# the same objects.
configure_and_build_sanitized() {
  if [ ! -f "$sanitize_dir/build.ninja" ]; then
    cmake -S "$here" -B "$sanitize_dir" -G Ninja -DCMAKE_CXX_COMPILER=clang++ \
      -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O2 -gline-tables-only" \
      -DRADIOPT_BUILD_BENCHMARKS=OFF -DRADIOPT_FUZZ=ON -DRADIOPT_UNITY_BUILD="$unity" >/dev/null
  fi
  cmake --build "$sanitize_dir" -j "$jobs"
}

# Runs each fuzz target for $fuzz_seconds over the committed seeds and
# regressions (read-only) plus a scratch corpus in the build tree. A crash
# fails the test command; its input stays in $sanitize_dir/fuzz-artifacts/.
# The fixed seed makes the test command's fuzzing a repeatable check (the
# same inputs in the same order on every machine, as far as time allows);
# exploring is a longer run with RADIOPT_FUZZ_SEED=0 (README "Hardening").
run_fuzzers() {
  local pids=() readers=(gltf goals points photometry grids manifest) failed=0
  for r in "${readers[@]}"; do
    local scratch="$sanitize_dir/fuzz-corpus/$r" artifacts="$sanitize_dir/fuzz-artifacts/$r"
    mkdir -p "$scratch" "$artifacts"
    local dict="$here/testdata/fuzz/json.dict"
    [ "$r" = gltf ] && dict="$here/testdata/fuzz/gltf.dict"
    [ "$r" = photometry ] && dict="$here/testdata/fuzz/photometry.dict"
    local dirs=("$scratch" "$here/testdata/fuzz/$r")
    [ -d "$here/testdata/fuzz/regressions/$r" ] && dirs+=("$here/testdata/fuzz/regressions/$r")
    "$sanitize_dir/tests/fuzz/fuzz_$r" -max_total_time="$fuzz_seconds" -seed="$fuzz_seed" -timeout=25 \
      -dict="$dict" -artifact_prefix="$artifacts/" -print_final_stats=1 "${dirs[@]}" \
      >"$sanitize_dir/fuzz-$r.log" 2>&1 &
    pids+=($!)
  done
  # All six at once: on two cores that is ~$fuzz_seconds of wall time.
  for i in "${!readers[@]}"; do
    local r="${readers[$i]}"
    if wait "${pids[$i]}"; then
      echo "fuzz_$r: $(grep -m1 -o 'stat::number_of_executed_units: *[0-9]*' \
        "$sanitize_dir/fuzz-$r.log" | grep -o '[0-9]*$') runs in ${fuzz_seconds} s, no crash"
    else
      failed=1
      tail -n 40 "$sanitize_dir/fuzz-$r.log" >&2
      echo "fuzz_$r: FAILED; the input is kept in $sanitize_dir/fuzz-artifacts/$r/ (log:" \
        "$sanitize_dir/fuzz-$r.log); add it to testdata/fuzz/regressions/$r/ once fixed" >&2
    fi
  done
  return $failed
}

# tests/hardening_skip.txt as one anchored ctest regex (dots taken literally).
hardening_skip_regex() {
  local names
  names=$(grep -v -e '^#' -e '^[[:space:]]*$' "$here/tests/hardening_skip.txt" | sed 's/[.]/\\./g' | paste -sd'|')
  echo "^($names)\$"
}

run_hardening() {
  # LeakSanitizer on; the first error aborts (so ctest and the fuzzers see a
  # crash, not a message in a passing log).
  export ASAN_OPTIONS="detect_leaks=1:abort_on_error=1"
  export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1"
  export ASAN_SYMBOLIZER_PATH=/usr/lib/llvm-14/bin/llvm-symbolizer
  local t0=$SECONDS
  configure_and_build_sanitized
  local t1=$SECONDS
  # Every stage's test binary, the tool tests (on the sanitized tools) and a
  # replay of the fuzz corpus (label "fuzz"), but for the few long runs listed
  # in tests/hardening_skip.txt (with why), which the Release run covers.
  local skip listed found
  skip="$(hardening_skip_regex)"
  listed=$(grep -c -v -e '^#' -e '^[[:space:]]*$' "$here/tests/hardening_skip.txt")
  found=$(ctest --test-dir "$sanitize_dir" -N -R "$skip" | grep -c 'Test *#' || true)
  if [ "$found" != "$listed" ]; then
    echo "setup: tests/hardening_skip.txt lists $listed tests, the sanitizer tree has $found of them:" \
      "a renamed or removed test must be renamed or removed there too" >&2
    return 1
  fi
  ctest --test-dir "$sanitize_dir" --output-on-failure -j "$jobs" -E "$skip"
  local t2=$SECONDS
  if [ "$fuzz_seconds" != 0 ]; then
    run_fuzzers
  fi
  local t3=$SECONDS
  echo "hardening: sanitizer build $((t1 - t0)) s, sanitizer tests $((t2 - t1)) s," \
    "fuzzing $((t3 - t2)) s"
}

# web/node_modules from the committed lock file, re-installed when the lock
# changes (npm ci; no network at run time).
install_web_packages() {
  local stamp="$here/web/node_modules/.radiopt-lock"
  if [ -f "$stamp" ] && cmp -s "$stamp" "$here/web/package-lock.json"; then return 0; fi
  echo "setup: npm ci in web/" >&2
  (cd "$here/web" && npm ci --no-audit --no-fund --loglevel=error >/dev/null)
  cp "$here/web/package-lock.json" "$stamp"
}

install_missing_packages
configure_and_build "$build_dir"
if [ "$mode" = test ] || [ "$mode" = run ]; then install_web_packages; fi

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
    if [ "$hardening" != 0 ]; then
      run_hardening
    fi
    ;;
  *)
    echo "usage: ./setup.sh run|test|build" >&2
    exit 2
    ;;
esac
