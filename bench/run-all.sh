#!/usr/bin/env bash
# Runs the benchmarks and writes docs/benchmarks.md from their output, and
# the summary table of README.md (between its "benchmarks:begin/end"
# markers) from the same figures:
#   - identification, once per lag-product clone the CPU supports (forced
#     with BALANCE_ID_ISA), each beside the per-lag GEMM baseline compiled
#     for the same instruction set (and the SSE2 one), and the numpy CR(10)
#     peer baseline;
#   - the hot loops beside their same-run baselines: MVAR/AIC, the
#     delayed-PD output-error fit, the gamma_1 grid, the DIP simulator;
#   - the service on its default path (cache on: miss and hit, gRPC and
#     REST) in the real server (bench_server_latency), small cached REST
#     identify throughput with the access log on (wrk, run_wrk.sh), and a
#     cohort over ScoreCohort (cohort_throughput.sh): subjects/s, CPU per
#     subject and the cores 100 000 subjects per hour need;
#   - every other Google Benchmark binary already built under $BUILD/bench/
#     (short runs).
# Nothing in the report is typed by hand: every figure is from this run,
# next to the same-run baseline it is compared with, with the load average
# (/proc/loadavg) read when it was measured. A part whose binaries are not
# built is skipped and the report says so.
#
#   bench/run-all.sh [build-dir]      (default: build)
#   BENCH_REPETITIONS=5 (identification, hot loops), COHORT_SUBJECTS=1000,
#   SERVER_CALLS=100 (per latency figure), WRK_SECONDS=10
#
# Build first what should be measured, e.g.
#   cmake --build build -j2 --target bench_identification bench_recovery \
#     bench_delay_roots bench_control_simulator bench_server_latency \
#     balance-id-server balance-id bench_clients_make_cohort
set -euo pipefail
cd "$(dirname "$0")/.."
BUILD="${1:-build}"
OUT="docs/benchmarks.md"
TMP="$(mktemp -d)"
trap 'rm -rf "$TMP"' EXIT
MIN_TIME="${BENCH_MIN_TIME:-0.05}"
REPS="${BENCH_REPETITIONS:-5}"
CORE="${BENCH_CORE:-0}"  # one core: the kernels are single-threaded

PYTHON=python3
python3 -c 'import numpy' 2>/dev/null || PYTHON=/usr/bin/python3

skip() {  # skip <why>: noted in the report
  echo "skipping $1" >&2
  echo "$1" >> "$TMP/skipped.txt"
}

note_load() {  # note_load <name>: the load average when <name> ran
  echo "$1 $(cut -d' ' -f1-3 /proc/loadavg)" >> "$TMP/loads.txt"
}

run() {  # run <name> <binary> [args...]: Google Benchmark JSON to $TMP/<name>.json
  local name="$1"; shift
  echo "running $name" >&2
  note_load "$name"
  taskset -c "$CORE" "$@" --benchmark_format=json \
    --benchmark_out_format=json --benchmark_out="$TMP/$name.json" >/dev/null
}

repeated=(--benchmark_min_time=0.2 --benchmark_repetitions="$REPS"
          --benchmark_report_aggregates_only=true)

ident_dir="$BUILD/bench/identification"
ident="$ident_dir/bench_identification"
[ -x "$ident" ] || { echo "build $ident first" >&2; exit 1; }
isas="$("$ident" --benchmark_list_tests=true --benchmark_filter='LagProductSumsIsa' |
        wc -l)"
names=(sse2 avx2 avx512)
for ((i = 0; i < isas; ++i)); do
  isa="${names[$i]}"
  # Estimate and kernel figures per clone; the full set once, native clone.
  if ((i == isas - 1)); then
    BALANCE_ID_ISA="$isa" run "identification-$isa" "$ident" "${repeated[@]}"
  else
    BALANCE_ID_ISA="$isa" run "identification-$isa" "$ident" "${repeated[@]}" \
      --benchmark_filter='Cr10|LagProductSums$|LagProductSumsNaive|Mvar'
  fi
done
echo "running numpy_cr" >&2
note_load numpy
taskset -c "$CORE" "$PYTHON" bench/identification/numpy_cr.py > "$TMP/numpy.json"

# The hot loops outside identification, repeated like identification.
hot() {  # hot <name> <binary> <filter>
  [ -x "$2" ] || { skip "$1: $2 not built"; return 0; }
  run "hot-$1" "$2" "${repeated[@]}" --benchmark_filter="$3"
}
hot recovery "$BUILD/bench/recovery/bench_recovery" 'FitAndSummarizeSubject/method:2/start:0|Baseline_MatMul256'
hot delay "$BUILD/bench/delay/bench_delay_roots" 'DecayRateGrid/n:200/threads:1|Baseline_Eigen26|RightmostRoot/'
hot simulator "$BUILD/bench/control/bench_control_simulator" 'SimulateDip|Baseline_Fixed4x4'

# The service: the real server in process on loopback, default path.
server_bench="$BUILD/bench/server/bench_server_latency"
if [ -x "$server_bench" ]; then
  # The native clone, and AVX2 forced when the CPU has a wider one.
  for ((i = isas - 1; i >= 1 && i >= isas - 2; --i)); do
    echo "running bench_server_latency (${names[$i]})" >&2
    note_load "server-${names[$i]}"
    BALANCE_ID_ISA="${names[$i]}" "$server_bench" "${SERVER_CALLS:-100}" \
      > "$TMP/server-${names[$i]}.txt"
  done
else
  skip "the service latencies: $server_bench not built"
fi
if [ -x "$BUILD/server/balance-id-server" ] && command -v wrk >/dev/null; then
  echo "running run_wrk.sh" >&2
  note_load wrk
  bench/server/run_wrk.sh "$BUILD" 0 > "$TMP/wrk.txt" 2>&1
else
  skip "REST throughput (run_wrk.sh): $BUILD/server/balance-id-server or wrk missing"
fi
if [ -x "$BUILD/server/balance-id-server" ] && [ -x "$BUILD/clients/balance-id" ] &&
   [ -x "$BUILD/bench/clients/bench_clients_make_cohort" ]; then
  echo "running cohort_throughput.sh" >&2
  note_load cohort
  bench/clients/cohort_throughput.sh "$BUILD" "${COHORT_SUBJECTS:-1000}" > "$TMP/cohort.txt"
else
  skip "cohort (cohort_throughput.sh): balance-id-server, balance-id or bench_clients_make_cohort not built"
fi

while IFS= read -r bin; do
  case "$(basename "$bin")" in
    bench_identification|bench_recovery|bench_delay_roots|bench_control_simulator) continue ;;
  esac
  # Google Benchmark binaries only (not through `grep -q`: with pipefail
  # its early exit can fail the pipe when ldd gets SIGPIPE).
  [[ "$(ldd "$bin" 2>/dev/null)" == *libbenchmark* ]] || continue
  run "other-$(basename "$bin")" "$bin" --benchmark_min_time="$MIN_TIME"
done < <(find "$BUILD/bench" -type f -executable -not -path '*/CMakeFiles/*' | sort)

"$PYTHON" bench/benchmarks_report.py "$TMP" "$OUT" README.md "$BUILD"
