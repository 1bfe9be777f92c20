#!/usr/bin/env bash
# Installs what is needed, builds vkrot with warnings as errors, and runs the whole test suite
# under ctest on lavapipe (or the default Vulkan device) with the validation layer on.
#   scripts/test.sh               60 s of libFuzzer per file reader (scripts/fuzz.sh), then the
#                                 suite in a RelWithDebInfo build (build-test/)
#   scripts/test.sh --sanitize    the same suite built with ASan + UBSan (build-asan/)
set -euo pipefail
cd "$(dirname "$0")/.."

dir=build-test
flags=(-DCMAKE_BUILD_TYPE=RelWithDebInfo -DVKROT_WERROR=ON)
if [[ "${1:-}" == "--sanitize" ]]; then
  dir=build-asan
  flags+=(-DVKROT_SANITIZE=ON)
  # lavapipe's JIT and the loader keep a few allocations for the process lifetime.
  export ASAN_OPTIONS=detect_leaks=0
  export UBSAN_OPTIONS=print_stacktrace=1
fi

scripts/install-deps.sh
cmake -S . -B "$dir" -G Ninja "${flags[@]}" >/dev/null
cmake --build "$dir"
echo "== Vulkan devices the suite will see (VKROT_DEVICE=${VKROT_DEVICE:-<automatic>}):"
"$dir/vkrot" devices || true
if [[ "${1:-}" != "--sanitize" ]]; then
  # The file readers under libFuzzer (ASan + UBSan), 60 s each; any finding fails. Before ctest,
  # so that ctest's summary is the run's last word.
  scripts/fuzz.sh 60
fi
ctest --test-dir "$dir" --output-on-failure -j "$(nproc)"
