#!/usr/bin/env bash
# Cohort throughput from CSV files on disk to summary.csv against one local
# balance-id-server over the ScoreCohort stream: generates SUBJECTS x 5
# trials x 9000 samples x 4 channels (skipped when DIR already holds them),
# starts the server on free ports with a fresh cache (the default path:
# cache on, every subject a miss), and times `balance-id cohort`. Prints
# wall time, subjects/s, the CPU seconds the server and the client spent
# per subject (from /proc/PID/stat and time(1)), and the cores a cohort of
# 100 000 subjects per hour needs at that CPU cost (server + client CPU per
# subject x 100 000 / 3600 s; the server's share alone beside it).
#   cohort_throughput.sh BUILD_DIR [SUBJECTS=1000] [DIR=/tmp/bid-cohort-bench] [extra cohort flags]
# TRANSPORT=rest scores through REST (NDJSON ScoreCohort batches) instead.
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
rest_port="$(sed -n 's/.*"rest": *\([0-9]*\).*/\1/p' "$work/ports.json")"
if [ "${TRANSPORT:-grpc}" = rest ]; then
  connect=(--rest "http://127.0.0.1:$rest_port")
else
  connect=(--grpc "127.0.0.1:$port")
fi
echo "transport: ${connect[*]}"
ticks="$(getconf CLK_TCK)"
server_cpu() {  # utime + stime of the server process, in seconds
  awk -v hz="$ticks" '{ sub(/^.*\) /, ""); printf "%.2f", ($12 + $13) / hz }' "/proc/$server_pid/stat"
}
cpu0="$(server_cpu)"
start=$(date +%s.%N)
/usr/bin/time -o "$work/client.time" -f "%U %S" "$build/clients/balance-id" "${connect[@]}" cohort --manifest "$dir/manifest.csv" \
  --out "$work/out" --progress lines "$@" >"$work/client.log"
end=$(date +%s.%N)
cpu1="$(server_cpu)"
rows=$(($(wc -l < "$work/out/summary.csv") - 1))
read -r client_user client_sys < "$work/client.time"
awk -v a="$start" -v b="$end" -v n="$subjects" -v s0="$cpu0" -v s1="$cpu1" \
    -v cu="$client_user" -v cs="$client_sys" -v rows="$rows" 'BEGIN {
  wall = b - a; server = s1 - s0; client = cu + cs
  printf "subjects: %d (summary rows: %d)\n", n, rows
  printf "wall time: %.1f s\n", wall
  printf "subjects per second: %.1f\n", n / wall
  printf "server CPU per subject: %.1f ms\n", 1000 * server / n
  printf "client CPU per subject: %.1f ms\n", 1000 * client / n
  printf "cores for 100000 subjects per hour: %.1f (server only: %.1f)\n",
         (server + client) / n * 100000 / 3600, server / n * 100000 / 3600
}'
