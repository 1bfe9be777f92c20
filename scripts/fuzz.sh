#!/usr/bin/env bash
# Builds the libFuzzer targets (fuzz/) with clang++, AddressSanitizer and UBSan in build-fuzz/,
# then runs each for the given number of seconds (default 60; both at once) from the seed corpus in
# fuzz/corpus/. Fails on any finding (crash, sanitizer report, broken round-trip invariant,
# timeout or out-of-memory); the input that triggered it is left as build-fuzz/<target>-crash-*.
# The mutation seed is fixed (FUZZ_SEED, default 1) so that a CI run explores the same inputs
# each time and a finding reproduces; FUZZ_SEED=0 lets libFuzzer pick one (longer local runs).
#   scripts/fuzz.sh [seconds]
set -euo pipefail
cd "$(dirname "$0")/.."

seconds=${1:-60}
seed=${FUZZ_SEED:-1}
dir=build-fuzz
cmake -S . -B "$dir" -G Ninja -DCMAKE_CXX_COMPILER=clang++ -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DVKROT_FUZZ=ON -DVKROT_BUILD_TESTS=OFF -DVKROT_SERVICE=OFF -DVKROT_WERROR=ON >/dev/null
cmake --build "$dir" -j2 --target ply_reader_fuzz xyz_reader_fuzz

export ASAN_OPTIONS=${ASAN_OPTIONS:-detect_leaks=1:abort_on_error=1}
export UBSAN_OPTIONS=${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}
# Both at once, one core each (libFuzzer runs one thread), each into its own log; the logs are
# printed after, one at a time.
declare -A pid
for format in ply xyz; do
  target=${format}_reader_fuzz
  work="$dir/corpus-$format"  # new inputs go here; the committed seeds are only read
  mkdir -p "$work"
  echo "== $target for ${seconds}s (log: $dir/$target.log)"
  "$dir/fuzz/$target" -seed="$seed" -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 \
    -max_len=65536 -print_final_stats=1 -artifact_prefix="$dir/$target-" \
    "$work" "fuzz/corpus/$format" >"$dir/$target.log" 2>&1 &
  pid[$format]=$!
done
failed=()
for format in ply xyz; do
  target=${format}_reader_fuzz
  if ! wait "${pid[$format]}"; then failed+=("$target"); fi
  echo "== $target"
  cat "$dir/$target.log"
done
if ((${#failed[@]})); then
  echo "fuzz: findings in ${failed[*]} (the inputs: $dir/<target>-crash-*; the logs above)" >&2
  exit 1
fi
echo "fuzz: no findings"
