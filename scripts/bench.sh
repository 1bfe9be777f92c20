#!/usr/bin/env bash
# Builds vkrot_bench with the project's normal flags and runs the full benchmark (BENCHMARKS.md):
#   scripts/bench.sh                          -> docs/bench-<cpu>-<isa>.{txt,json,png,md}
#   scripts/bench.sh docs/bench-rtx4090       -> docs/bench-rtx4090.{txt,json,png,md}
#   scripts/bench.sh docs/bench-x --ops slerp --sizes 1M   (extra flags go to vkrot_bench)
#   scripts/bench.sh --isa all                (the CPU fast path once per SIMD target too)
# The default name says which CPU and instruction set ran it (e.g.
# docs/bench-amd-epyc-f26-m2-avx512), so runs on different machines do not overwrite each other.
# The build is RelWithDebInfo (-O2 -g -DNDEBUG, no -march; BENCH_BUILD_TYPE=Release for -O3) in
# build-bench/, without the tests; the -march=native peer rows are built for the machine anyway.
# Takes about 5-10 minutes on a 2-core machine; run it on an otherwise idle machine if you can
# (the output records the load average, CPU pressure and each row's CPU share).
set -euo pipefail
cd "$(dirname "$0")/.."

# ---- the output's name: CPU model, family and model number, best SIMD level (isa helper's block)
cpu_field() { sed -n "s/^$1[[:space:]]*: //p" /proc/cpuinfo 2>/dev/null | head -n1; }
cpu_slug=$(printf '%s-f%s-m%s' "$(cpu_field 'model name')" "$(cpu_field 'cpu family')" \
  "$(cpu_field 'model')" | tr 'A-Z' 'a-z' | sed -e 's/([^)]*)//g' -e 's/[^a-z0-9]\+/-/g' \
  -e 's/^-//' -e 's/-$//')
cpu_flags=" $(cpu_field flags) "
case "$cpu_flags" in
  *" avx512f "*) isa=avx512 ;;
  *" avx2 "*) isa=avx2 ;;
  *" sse4_2 "*|*" sse4_1 "*) isa=sse4 ;;
  *" ssse3 "*) isa=ssse3 ;;
  *) isa=sse2 ;;
esac
prefix=docs/bench-${cpu_slug:-unknown-cpu}-$isa
# ---- end of the isa helper's block
if [[ $# -gt 0 && "$1" != -* ]]; then
  prefix=$1
  shift
fi
mkdir -p "$(dirname "$prefix")"

cmake -S . -B build-bench -G Ninja -DCMAKE_BUILD_TYPE="${BENCH_BUILD_TYPE:-RelWithDebInfo}" -DVKROT_WERROR=ON \
  -DVKROT_BUILD_TESTS=OFF -DVKROT_BUILD_BENCH=ON >/dev/null
cmake --build build-bench -j "${BENCH_JOBS:-2}" --target vkrot_bench
echo "== uptime before the run: $(uptime)" >&2
build-bench/bench/vkrot_bench --json "$prefix.json" "$@" | tee "$prefix.txt"
/usr/bin/python3 scripts/plot-bench.py "$prefix.json" "$prefix.png" --markdown "$prefix.md"

# --- vkrot selftest (issue 12 §3): the full self-test's JSON beside the benchmark's outputs
# (<prefix>-selftest.json), on the device VKROT_DEVICE names (default: automatic). Its exit code
# is reported, not fatal: a device beyond a bound is a finding, not a broken benchmark.
cmake --build build-bench -j "${BENCH_JOBS:-2}" --target vkrot_cli
if build-bench/vkrot selftest --json "$prefix-selftest.json" >"$prefix-selftest.txt"; then
  echo "== selftest: every row within its bound ($prefix-selftest.json)" >&2
else
  echo "== selftest: rows beyond their bounds, see $prefix-selftest.txt" >&2
fi
