#!/usr/bin/env bash
# Installs what is needed, builds vkrot with warnings as errors, and runs every test on lavapipe
# (or the default Vulkan device) with the validation layer on:
#   scripts/test.sh               all of it, as CI does (about 45 minutes on 2 cores):
#                                 1. the suite under ctest in a RelWithDebInfo build (build-test/),
#                                    with examples/consumer built against the install, the
#                                    shared library, and (as root) the .deb
#                                 2. 60 s of libFuzzer per file reader (scripts/fuzz.sh)
#                                 3. the concurrency tests built with ThreadSanitizer (build-tsan/)
#                                 4. the suite again built with ASan + UBSan (build-asan/)
#   scripts/test.sh --suite       1 only (a few minutes: for development)
#   scripts/test.sh --tsan        3 only
#   scripts/test.sh --sanitize    4 only
# VKROT_LAVAPIPE=1 pins the Vulkan loader to lavapipe (scripts/lavapipe-env.sh); VKROT_DEVICE
# picks one of several devices (vkrot devices lists them).
# Any failure stops the run with a non-zero exit; ctest's summary is the last word of each suite
# (the ASan + UBSan suite runs last, so its summary closes the run).
set -euo pipefail
cd "$(dirname "$0")/.."

mode=${1:-all}
case "$mode" in
  all | --suite | --sanitize | --tsan) ;;
  *) echo "usage: scripts/test.sh [--suite | --sanitize | --tsan]" >&2; exit 2 ;;
esac

scripts/install-deps.sh
# VKROT_LAVAPIPE=1: every Vulkan test on lavapipe, even where a GPU is present.
if [[ ${VKROT_LAVAPIPE:-0} == 1 ]]; then
  # shellcheck source=scripts/lavapipe-env.sh
  . scripts/lavapipe-env.sh
fi

# Every build here: -g1 (line tables: backtraces and sanitizer reports keep files and lines) is
# a third faster to compile than -g, and nothing here runs a debugger.
flags_o2="-O2 -g1 -DNDEBUG"
# The TSan and ASan builds are unity builds (CMAKE_UNITY_BUILD: each library's sources compiled
# in a few batches, so the Vulkan-Hpp, gRPC and GoogleTest headers are parsed once per batch):
# minutes less on 2 cores. The first suite builds every source on its own, as a developer's
# build does, so a source that leans on another's includes still fails there.
unity="-DCMAKE_UNITY_BUILD=ON"

# Builds and runs the suite in build dir $1 with extra CMake flags $2...; $CTEST_ARGS, if set,
# goes to ctest too.
suite() {
  local dir=$1
  shift
  cmake -S . -B "$dir" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DVKROT_WERROR=ON \
    -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="$flags_o2" "$@" >/dev/null
  cmake --build "$dir"
  echo "== Vulkan devices the suite will see (VKROT_DEVICE=${VKROT_DEVICE:-<automatic>}):"
  "$dir/vkrot" devices || true
  # shellcheck disable=SC2086 # CTEST_ARGS is a list of arguments
  ctest --test-dir "$dir" --output-on-failure -j "$(nproc)" ${CTEST_ARGS:-}
}

if [[ "$mode" == all || "$mode" == --suite ]]; then
  echo "== the suite"
  # As root (CI), the suite also tests the .deb: dpkg -i, the consumer against /usr, dpkg -r.
  deb=OFF
  [[ $(id -u) == 0 ]] && deb=ON
  suite build-test -DVKROT_TEST_DEB=$deb
fi
if [[ "$mode" == all ]]; then
  echo "== the file readers under libFuzzer"
  scripts/fuzz.sh 60
fi
if [[ "$mode" == all || "$mode" == --tsan ]]; then
  # The concurrency tests only (tests/concurrency_test.cpp: threads and async calls on one
  # Engine per backend, batching, shared devices; tests/small_calls_test.cpp: batches of small
  # calls), with ThreadSanitizer; any report fails the
  # run. 200 calls per thread in the stress test instead of 2000 (TSan is ~10x slower); the
  # driver (lavapipe, the loader, the validation layer) is not instrumented, and
  # scripts/tsan.supp lists the suppressions it needs, each with its reason.
  echo "== the concurrency tests under ThreadSanitizer"
  # -O1 -g1, as under ASan below: a quarter less compile time than -O2, and TSan's reports
  # keep their lines.
  cmake -S . -B build-tsan -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DVKROT_WERROR=ON \
    -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -g1 -DNDEBUG" -DCMAKE_CXX_FLAGS="-fsanitize=thread" -DCMAKE_EXE_LINKER_FLAGS="-fsanitize=thread" \
    -DVKROT_BUILD_BENCH=OFF -DVKROT_BUILD_PROBE=OFF "$unity" >/dev/null
  cmake --build build-tsan --target concurrency_test cache_writer small_calls_test
  export TSAN_OPTIONS="halt_on_error=1 exitcode=66 suppressions=$PWD/scripts/tsan.supp"
  VKROT_STRESS_CALLS=200 VK_LAYER_ENABLES=VK_VALIDATION_FEATURE_ENABLE_SYNCHRONIZATION_VALIDATION_EXT \
    build-tsan/tests/concurrency_test
  VK_LAYER_ENABLES=VK_VALIDATION_FEATURE_ENABLE_SYNCHRONIZATION_VALIDATION_EXT build-tsan/tests/small_calls_test
  unset TSAN_OPTIONS
fi
if [[ "$mode" == all || "$mode" == --sanitize ]]; then
  echo "== the suite under ASan + UBSan"
  # lavapipe's JIT and the loader keep a few allocations for the process lifetime. The
  # benchmark and the probes are left out here (their smoke test ran in the first suite), and
  # the stress test makes 500 calls per thread instead of 2000 (the first suite ran them all;
  # under ASan they cost about 2 minutes of the run's 45).
  # -O1 -g1 (line tables only), as the sanitizers' own docs suggest: it compiles in about half
  # the time of -O2 -g with ASan, and reports keep function names and lines. The "plain."
  # copies of the Vulkan kernel tests are left out: they differ from the others in the shader
  # (the untuned kernel) only, which the first suite checked; the host code they run is the same.
  # The SIMD kernels are compiled for AVX3, AVX2 and the baseline only here (VKROT_SIMD_SKIP:
  # SSSE3 and SSE4 left out; the first suite tested them): a minute less on 2 cores.
  # The tests share one precompiled header here (VKROT_TEST_PCH, cmake/TestPch.cmake), the
  # libraries are unity builds ($unity above), and the tests'
  # own sources and the SIMD kernels are built without UBSan (tests/ and src/cpufast/
  # CMakeLists.txt say why).
  CTEST_ARGS="-E ^plain\\." ASAN_OPTIONS=detect_leaks=0 \
    UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 VKROT_STRESS_CALLS=500 \
    suite build-asan -DVKROT_SANITIZE=ON -DVKROT_BUILD_BENCH=OFF -DVKROT_BUILD_PROBE=OFF \
    -DVKROT_TEST_PCH=ON -DVKROT_SIMD_SKIP="HWY_SSSE3|HWY_SSE4" "$unity" -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -g1 -DNDEBUG"
fi
