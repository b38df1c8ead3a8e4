#!/usr/bin/env bash
# Small-request REST throughput with wrk on loopback, and RSS over a long
# run. Usage: bench/server/run_wrk.sh [build-dir] [seconds-for-rss-run]
# (0 skips the RSS run); WRK_SECONDS per wrk figure (10). Starts ./<build>/server/balance-id-server on free
# ports with a temp cache and the access log on (its default: one stderr
# line per request, written here to a file; ACCESS_LOG=false turns it off),
# then:
#   1. GET /healthz                       (transport floor)
#   2. POST /v1:identifySystem, small body, cache hit (the realistic small call)
#   3. GET /v1/capabilities
#   4. the POST of (2) for N seconds while sampling VmRSS every 5 s.
set -euo pipefail
build=${1:-build}
rss_seconds=${2:-60}
access_log=${ACCESS_LOG:-true}
wrk_seconds=${WRK_SECONDS:-10}
root=$(cd "$(dirname "$0")/../.." && pwd)
bin="$root/$build/server/balance-id-server"
tmp=$(mktemp -d)
trap 'kill $pid 2>/dev/null || true; wait $pid 2>/dev/null || true; rm -rf "$tmp"' EXIT
"$bin" --rest-addr=127.0.0.1:0 --grpc-addr=127.0.0.1:0 --cache="$tmp/cache.sqlite" \
  --access-log="$access_log" --ports-file="$tmp/ports.json" --threads=8 2>"$tmp/access.log" &
pid=$!
for _ in $(seq 100); do [ -s "$tmp/ports.json" ] && break; sleep 0.05; done
port=$(sed -E 's/.*"rest":([0-9]+).*/\1/' "$tmp/ports.json")
url="http://127.0.0.1:$port"
# shellcheck source=bench/server/small_identify_wrk.sh
source "$root/bench/server/small_identify_wrk.sh"
write_small_identify "$tmp"
curl -s -o /dev/null -H 'Content-Type: application/json' --data @"$tmp/body.json" "$url/v1:identifySystem"
echo "== access log: $access_log"
echo "== GET /healthz"; wrk -t2 -c32 -d"${wrk_seconds}"s "$url/healthz" | grep -E "Requests/sec|Latency"
echo "== POST /v1:identifySystem (small, cache hit)"; wrk -t2 -c32 -d"${wrk_seconds}"s -s "$tmp/post.lua" "$url/v1:identifySystem" | grep -E "Requests/sec|Latency|Non-2xx"
echo "== GET /v1/capabilities"; wrk -t2 -c32 -d"${wrk_seconds}"s "$url/v1/capabilities" | grep -E "Requests/sec|Latency"
echo "== access log lines written: $(wc -l < "$tmp/access.log")"
[ "$rss_seconds" -gt 0 ] || exit 0
echo "== RSS during ${rss_seconds}s of POST load (kB)"
( for _ in $(seq 0 5 "$rss_seconds"); do grep VmRSS /proc/$pid/status | awk '{printf "%s ", $2}'; sleep 5; done; echo ) &
sampler=$!
wrk -t2 -c32 -d"${rss_seconds}s" -s "$tmp/post.lua" "$url/v1:identifySystem" | grep -E "Requests/sec"
wait $sampler
