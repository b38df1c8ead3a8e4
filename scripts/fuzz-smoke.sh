#!/usr/bin/env bash
# The test suite's fuzz smoke (ctest test fuzz_smoke): builds the libFuzzer
# targets of tests/fuzz with clang, AddressSanitizer and
# UndefinedBehaviorSanitizer in their own build directory, then runs each
# for a few seconds on a scratch copy of its seed corpus. Fails on a crash,
# a sanitizer report, a leak, an input slower than 10 s or a resident set
# over 2 GB; prints each target's executions.
#
#   scripts/fuzz-smoke.sh BUILD_DIR [SECONDS_PER_TARGET]   (default 15)
#
# Longer runs and what they found: docs/RELIABILITY.md ("Fuzzing").
set -euo pipefail
src=$(cd "$(dirname "$0")/.." && pwd)
build=${1:?usage: fuzz-smoke.sh BUILD_DIR [SECONDS_PER_TARGET]}
seconds=${2:-15}
targets=(json_decode protobuf_body ndjson_cohort assess_csv recording_text server_flags)

launcher=()
if command -v ccache > /dev/null; then
  launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache -DCMAKE_C_COMPILER_LAUNCHER=ccache)
fi
# -O1 with line tables: the usual fuzzing build (fast to compile, readable
# stack traces); assertions stay on.
CC=clang CXX=clang++ cmake -S "$src" -B "$build" -G Ninja "${launcher[@]}" \
  -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -gline-tables-only" \
  -DCMAKE_CXX_FLAGS="-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=undefined" \
  -DBALANCE_ID_FUZZ=ON -DBALANCE_ID_BUILD_BENCH=OFF > "$build.configure.log" 2>&1 ||
  { cat "$build.configure.log"; exit 1; }
cmake --build "$build" -j2 --target balance_id_fuzz

scratch=$(mktemp -d)
trap 'rm -rf "$scratch"' EXIT
export ASAN_OPTIONS=malloc_context_size=0:detect_leaks=1
export UBSAN_OPTIONS=print_stacktrace=1
status=0
for t in "${targets[@]}"; do
  mkdir -p "$scratch/$t/corpus"
  cp -r "$src/tests/fuzz/corpus/$t/." "$scratch/$t/corpus/"
  log=$scratch/$t/log.txt
  if "$build/tests/fuzz/${t}_fuzz" -max_total_time="$seconds" -timeout=10 \
      -rss_limit_mb=2048 -print_final_stats=1 -artifact_prefix="$scratch/$t/" \
      "$scratch/$t/corpus" > "$log" 2>&1; then
    echo "$t: $(sed -n 's/^stat::number_of_executed_units: *//p' "$log") executions, 0 crashes"
  else
    echo "$t: FAILED; the input and the report:"
    ls "$scratch/$t"/crash-* "$scratch/$t"/leak-* "$scratch/$t"/timeout-* \
      "$scratch/$t"/oom-* 2>/dev/null || true
    tail -n 60 "$log"
    status=1
  fi
done
exit $status
