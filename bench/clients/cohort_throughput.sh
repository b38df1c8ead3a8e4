#!/usr/bin/env bash
# Cohort throughput from CSV files on disk to summary.csv against one local
# balance-id-server: generates SUBJECTS x 5 trials x 9000 samples x 4
# channels (skipped when DIR already holds them), starts the server on
# free ports with a fresh cache, and times `balance-id cohort`; prints the
# server's CPU time too (subjects per CPU-second = per-core throughput).
#   cohort_throughput.sh BUILD_DIR [SUBJECTS=1000] [DIR=/tmp/bid-cohort-bench] [extra cohort flags]
set -euo pipefail
build="$1"; subjects="${2:-1000}"; dir="${3:-/tmp/bid-cohort-bench-$subjects}"; shift $(( $# < 3 ? $# : 3 ))
if [ ! -s "$dir/manifest.csv" ]; then
  echo "generating $subjects subjects in $dir"
  "$build/bench/clients/bench_clients_make_cohort" "$subjects" 5 9000 "$dir"
fi
echo "input: $(du -sh "$dir" | cut -f1) of CSV"
work="$(mktemp -d)"
trap 'kill -TERM $server_pid 2>/dev/null; wait $server_pid 2>/dev/null; rm -rf "$work"' EXIT
"$build/server/balance-id-server" --rest-addr 127.0.0.1:0 --grpc-addr 127.0.0.1:0 \
  --cache "$work/cache.sqlite" --ports-file "$work/ports.json" >"$work/server.log" 2>&1 &
server_pid=$!
for _ in $(seq 1 300); do [ -s "$work/ports.json" ] && break; sleep 0.1; done
port="$(sed -n 's/.*"grpc": *\([0-9]*\).*/\1/p' "$work/ports.json")"
start=$(date +%s.%N)
/usr/bin/time -f "client: %U s user, %S s sys, %e s wall, %M KB max RSS" "$build/clients/balance-id" --grpc "127.0.0.1:$port" cohort --manifest "$dir/manifest.csv" \
  --out "$work/out" --progress lines "$@"
end=$(date +%s.%N)
echo "wall time: $(awk -v a="$start" -v b="$end" 'BEGIN { printf "%.1f", b - a }') s for $subjects subjects"
echo "summary rows: $(($(wc -l < "$work/out/summary.csv") - 1))"
# The server's CPU time (utime + stime, fields 14 and 15 of /proc/PID/stat,
# in clock ticks) over start-up and the cohort: subjects per CPU-second is
# the per-core throughput, unaffected by other load on a shared machine.
cpu_s="$(awk -v hz="$(getconf CLK_TCK)" '{ printf "%.2f", ($14 + $15) / hz }' "/proc/$server_pid/stat")"
echo "server CPU: $cpu_s s; $(awk -v n="$subjects" -v c="$cpu_s" 'BEGIN { printf "%.1f", n / c }') subjects per CPU-second"
