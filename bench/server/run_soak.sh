#!/usr/bin/env bash
# Saturation and soak of one balance-id server (docs/RELIABILITY.md, "Load
# and soak"). Usage:
#   bench/server/run_soak.sh [build-dir] [saturation-seconds] [soak-seconds]
# (defaults build, 60, 600). Starts <build>/server/balance-id-server on free
# loopback ports with a fresh SQLite cache and its defaults (access log on,
# written to a file), then:
#   1. bench_load_mix closed loop for the saturation seconds: the mix of
#      load_mix.cc over gRPC and REST, its calls/s the saturation rate;
#   2. wrk on REST for the saturation seconds: the small cached identify;
#   3. bench_load_mix open loop at 70 % of (1) for the soak seconds,
#      sampling the server's resident set and open descriptors every 10 s.
set -euo pipefail
build=${1:-build}
saturation=${2:-60}
soak=${3:-600}
root=$(cd "$(dirname "$0")/../.." && pwd)
bin="$root/$build/server/balance-id-server"
load="$root/$build/bench/server/bench_load_mix"
tmp=$(mktemp -d)
trap 'kill $pid 2>/dev/null || true; wait $pid 2>/dev/null || true; rm -rf "$tmp"' EXIT
"$bin" --rest-addr=127.0.0.1:0 --grpc-addr=127.0.0.1:0 --cache="$tmp/cache.sqlite" \
  --ports-file="$tmp/ports.json" 2>"$tmp/server.log" &
pid=$!
for _ in $(seq 100); do [ -s "$tmp/ports.json" ] && break; sleep 0.05; done
rest=$(sed -E 's/.*"rest":([0-9]+).*/\1/' "$tmp/ports.json")
grpc=$(sed -E 's/.*"grpc":([0-9]+).*/\1/' "$tmp/ports.json")
echo "== server pid $pid, $(nproc) cores, load average $(cut -d' ' -f1-3 /proc/loadavg)"
echo "== 1. saturation, closed loop, ${saturation} s"
"$load" --grpc=127.0.0.1:$grpc --rest=127.0.0.1:$rest --seconds="$saturation" \
  --workers=16 --server-pid=$pid --sample=10 | tee "$tmp/saturation.txt"
rate=$(sed -nE 's/^total [0-9]+ calls, ([0-9.]+) calls\/s.*/\1/p' "$tmp/saturation.txt")
echo "== 2. wrk, REST small cached identify, ${saturation} s"
# shellcheck source=bench/server/small_identify_wrk.sh
source "$root/bench/server/small_identify_wrk.sh"
write_small_identify "$tmp"
wrk -t2 -c32 -d"${saturation}s" --latency -s "$tmp/post.lua" "http://127.0.0.1:$rest/v1:identifySystem" |
  grep -E "Requests/sec|Latency|50%|99%|Non-2xx|Socket errors"
soak_rate=$(python3 -c "print(round(0.7 * $rate, 1))")
echo "== 3. soak, open loop at 70 % = ${soak_rate} calls/s, ${soak} s"
"$load" --grpc=127.0.0.1:$grpc --rest=127.0.0.1:$rest --seconds="$soak" \
  --rate="$soak_rate" --workers=32 --server-pid=$pid --sample=10
echo "== server log lines: $(wc -l < "$tmp/server.log")"
