#!/usr/bin/env bash
# Three balance-id-server replicas behind a real nginx, rendered from the
# same template as docker/compose.yaml (docker/nginx/balance-id-lb.conf.in),
# all on loopback, no containers. A cohort goes through the balancer over
# gRPC (`balance-id cohort`, ScoreCohort streams) and, at the same time,
# over REST (`balance-id --rest ... identify`, one call per subject); one
# replica is killed with SIGKILL while both are running. Checks:
#   1. nothing lost: every subject has an ok result on both transports;
#   2. every result equals the one a single server gives (same numbers,
#      only the cache status may differ);
#   3. nginx saw the killed replica fail (error log names its ports);
#   4. the /metrics counters of the surviving replicas equal the attempts
#      nginx sent them, and nginx answered every REST call exactly once
#      with 200: every request is accounted for.
#
#   multi_replica_lb.sh REPO_DIR SERVER_BINARY CLI_BINARY [SUBJECTS=120]
# Exits 77 (ctest: skipped) when nginx is not installed.
set -euo pipefail
repo="$1"; server="$(readlink -f "$2")"; cli="$(readlink -f "$3")"; subjects="${4:-120}"
nginx_bin="${NGINX:-$(command -v nginx || echo /usr/sbin/nginx)}"
[ -x "$nginx_bin" ] || { echo "SKIP: nginx not installed (scripts/install-deps.sh installs nginx-light)"; exit 77; }
# Identify flags for every call: enough work per subject (CR(m) with the
# jackknife over trials) that the kill lands while the cohort is running.
read -r -a identify_flags <<<"${DEPLOY_TEST_IDENTIFY_FLAGS:---jackknife}"

work="$(mktemp -d)"
pids=()
nginx_pid=""
cleanup() {
  [ -z "$nginx_pid" ] || kill -TERM "$nginx_pid" 2>/dev/null || true
  for pid in "${pids[@]}"; do kill -TERM "$pid" 2>/dev/null || true; done
  for pid in "${pids[@]}" $nginx_pid; do wait "$pid" 2>/dev/null || true; done
  [ -n "${KEEP_WORK:-}" ] || rm -rf "$work"
}
trap cleanup EXIT
fail() {
  echo "FAIL: $*" >&2
  for f in "$work"/lb/log/error.log "$work"/replica-*.log; do
    [ -f "$f" ] && { echo "--- $f ---" >&2; tail -n 15 "$f" >&2; }
  done
  exit 1
}
start_time=$(date +%s)

# Subjects: 3 trials x 2000 samples of a two-channel AR(1) system.
bash "$repo/scripts/make-sway-cohort.sh" "$work/data" "$subjects" 3 2000

# start_server NAME CACHE_FILE: sets started_pid, started_grpc, started_rest.
start_server() {
  local name="$1" cache="$2"
  "$server" --rest-addr 127.0.0.1:0 --grpc-addr 127.0.0.1:0 --cache "$cache" \
    --ports-file "$work/$name.ports" >"$work/$name.log" 2>&1 &
  started_pid=$!
  pids+=("$started_pid")
  for _ in $(seq 1 300); do
    [ -s "$work/$name.ports" ] && break
    kill -0 "$started_pid" 2>/dev/null || fail "$name exited during start-up"
    sleep 0.1
  done
  [ -s "$work/$name.ports" ] || fail "$name did not write its ports"
  started_grpc="$(sed -n 's/.*"grpc": *\([0-9]*\).*/\1/p' "$work/$name.ports")"
  started_rest="$(sed -n 's/.*"rest": *\([0-9]*\).*/\1/p' "$work/$name.ports")"
}

# rest_cohort URL OUT_DIR: one REST identify call per subject, 3 at a time,
# each result in OUT_DIR/<pseudonym>.csv.
rest_cohort() {
  mkdir -p "$2"
  tail -n +2 "$work/data/manifest.csv" | tr ',;' '  ' \
    | BID_URL="$1" BID_OUT="$2" xargs -P 3 -L 1 bash -c 'p="$1"; shift; cd "$0/data" \
        && "$BID_CLI" --rest "$BID_URL" --retries 6 --csv identify --bypass-cache "$@" $BID_FLAGS > "$BID_OUT/$p.csv.part" \
        && mv "$BID_OUT/$p.csv.part" "$BID_OUT/$p.csv"' "$work"
}
export BID_CLI="$cli" BID_FLAGS="${identify_flags[*]}"

# Results without the cache status (the only field allowed to differ).
strip_summary() { awk -F, 'NR == 1 { for (i = 1; i <= NF; i++) if ($i == "cache") c = i } { if (c) $c = ""; print }' OFS=, "$1"; }
strip_rest() { grep -v '^metadata\.' "$1"; }

# --- 1. Reference: one server, its own cache. ------------------------------
start_server reference "$work/reference/cache.sqlite"
ref_pid=$started_pid; ref_grpc=$started_grpc; ref_rest=$started_rest
"$cli" --grpc "127.0.0.1:$ref_grpc" cohort --manifest "$work/data/manifest.csv" --out "$work/ref-grpc" \
  --progress none "${identify_flags[@]}" >"$work/ref-grpc.out" 2>&1 || { cat "$work/ref-grpc.out"; fail "reference cohort"; }
rest_cohort "http://127.0.0.1:$ref_rest" "$work/ref-rest" \
  || fail "reference REST calls"
kill -TERM "$ref_pid"; wait "$ref_pid" || fail "reference server exit code"
echo "ok: reference run, one server ($(( $(date +%s) - start_time )) s so far)"

# --- 2. Three replicas, one shared cache file, nginx in front. ------------
replicas=(); replica_pids=()
for r in 1 2 3; do
  start_server "replica-$r" "$work/shared/cache.sqlite"
  replica_pids+=("$started_pid"); replicas+=("127.0.0.1:$started_rest:$started_grpc")
done
read -r lb_rest lb_grpc < <(/usr/bin/python3 -c '
import socket
s = [socket.socket() for _ in range(2)]
for x in s: x.bind(("127.0.0.1", 0))
print(*[x.getsockname()[1] for x in s])')
mkdir -p "$work/lb/log"
bash "$repo/docker/nginx/render-conf.sh" "$work/lb/nginx.conf" "127.0.0.1:$lb_rest" "127.0.0.1:$lb_grpc" "$work/lb/run" \
  "$work/lb/log/error.log" "$work/lb/log/access.log" "${replicas[@]}"
"$nginx_bin" -p "$work/lb" -c "$work/lb/nginx.conf" -e "$work/lb/log/error.log" &
nginx_pid=$!
for _ in $(seq 1 100); do
  curl -fsS "http://127.0.0.1:$lb_rest/lb-healthz" >/dev/null 2>&1 && break
  kill -0 "$nginx_pid" 2>/dev/null || fail "nginx exited during start-up"
  sleep 0.1
done
curl -fsS "http://127.0.0.1:$lb_rest/readyz" >/dev/null || fail "GET /readyz through the balancer"
echo "ok: 3 replicas (${replicas[*]}) behind nginx (REST $lb_rest, gRPC $lb_grpc)"

# --- 3. Both cohorts through the balancer; kill -9 replica 2 mid-run: once
# a quarter of the gRPC cohort is done (the REST calls, one client process
# each, are slower and then still running). 3 streams: one per replica.
"$cli" --grpc "127.0.0.1:$lb_grpc" --retries 6 cohort --manifest "$work/data/manifest.csv" --out "$work/lb-grpc" \
  --streams 3 --window 6 --progress none "${identify_flags[@]}" >"$work/lb-grpc.out" 2>&1 &
grpc_client=$!
rest_cohort "http://127.0.0.1:$lb_rest" "$work/lb-rest" \
  >"$work/lb-rest.out" 2>&1 &
rest_client=$!
victim_pid="${replica_pids[1]}"
IFS=: read -r _ victim_rest victim_grpc <<<"${replicas[1]}"
quarter=$(( subjects / 4 ))
for _ in $(seq 1 600); do
  done_grpc=$( { cat "$work/lb-grpc/journal.jsonl" 2>/dev/null || true; } | wc -l)
  done_rest=$( { find "$work/lb-rest" -name "*.csv" 2>/dev/null || true; } | wc -l)
  [ "$done_grpc" -ge "$quarter" ] && [ "$done_rest" -ge 1 ] && break
  sleep 0.02
done
[ "$done_grpc" -lt "$subjects" ] && [ "$done_rest" -lt "$subjects" ] \
  || fail "a cohort finished before the kill ($done_grpc gRPC, $done_rest REST of $subjects): give each subject more work"
curl -fsS "http://127.0.0.1:$victim_rest/metrics" > "$work/victim-before-kill.prom" || true
kill -KILL "$victim_pid"
wait "$victim_pid" 2>/dev/null || true
echo "ok: killed replica 2 (SIGKILL) after $done_grpc gRPC and $done_rest REST subjects of $subjects"
wait "$grpc_client" || { cat "$work/lb-grpc.out"; fail "gRPC cohort through the balancer"; }
wait "$rest_client" || { cat "$work/lb-rest.out"; fail "REST calls through the balancer"; }

# --- 4. Nothing lost, same numbers. ----------------------------------------
ok_rows=$(grep -c ',ok,' "$work/lb-grpc/summary.csv" || true)
[ "$ok_rows" -eq "$subjects" ] || fail "gRPC: $ok_rows of $subjects subjects ok"
diff <(strip_summary "$work/ref-grpc/summary.csv") <(strip_summary "$work/lb-grpc/summary.csv") >"$work/diff" \
  || { head "$work/diff"; fail "gRPC results through the balancer differ from the single server"; }
echo "ok: gRPC cohort: $subjects/$subjects subjects, every result identical to the single server"
rest_done=$(find "$work/lb-rest" -name '*.csv' | wc -l)
[ "$rest_done" -eq "$subjects" ] || fail "REST: $rest_done of $subjects subjects answered"
for f in "$work"/ref-rest/*.csv; do
  cmp -s <(strip_rest "$f") <(strip_rest "$work/lb-rest/$(basename "$f")") \
    || fail "REST result $(basename "$f") differs from the single server"
done
echo "ok: REST calls: $subjects/$subjects subjects, every result identical to the single server"

# --- 5. The balancer saw the replica go down. -------------------------------
for port in "$victim_rest" "$victim_grpc"; do
  grep -E "(failed|prematurely closed|reset).*upstream: \"[a-z]+://127\.0\.0\.1:$port" "$work/lb/log/error.log" \
    >"$work/victim-errors-$port" || fail "nginx error log does not show replica 2 (port $port) failing"
  echo "ok: nginx marked replica 2 ($port) failed: $(wc -l < "$work/victim-errors-$port") upstream errors," \
    "first: $(head -n1 "$work/victim-errors-$port" | grep -oE '\([0-9]+: [^)]*\)|prematurely closed[^,]*' | head -n1)"
done

# --- 6. Every request accounted for. -----------------------------------------
# attempts PATH PORT: upstream attempts nginx sent to 127.0.0.1:PORT for PATH
# ($upstream_addr lists every attempt of a request, comma-separated).
attempts() {
  grep -F "\"POST $1 " "$work/lb/log/access.log" | sed -n 's/.* upstream="\([^"]*\)".*/\1/p' \
    | tr ',' '\n' | tr -d ' ' | grep -cx "127.0.0.1:$2" || true
}
# served TRANSPORT METHOD PORT: that replica's balance_requests_total, all codes.
served() {
  curl -fsS "http://127.0.0.1:$3/metrics" \
    | awk -v t="$1" -v m="$2" '$1 ~ "^balance_requests_total\\{transport=\"" t "\",method=\"" m "\"" { s += $2 } END { print s + 0 }'
}
sleep 0.5  # the last stream's metrics are recorded as it closes
rest_sum=0; grpc_sum=0
for r in 0 2; do
  IFS=: read -r _ rest grpc <<<"${replicas[$r]}"
  for pass in $(seq 1 20); do
    a_rest=$(attempts /v1:identifySystem "$rest"); s_rest=$(served rest IdentifySystem "$rest")
    a_grpc=$(attempts /balance.v1.BalanceService/ScoreCohort "$grpc"); s_grpc=$(served grpc ScoreCohort "$rest")
    [ "$a_rest" -eq "$s_rest" ] && [ "$a_grpc" -eq "$s_grpc" ] && break
    sleep 0.25
  done
  [ "$a_rest" -eq "$s_rest" ] || fail "replica $((r + 1)): nginx sent $a_rest REST calls, its /metrics counts $s_rest"
  [ "$a_grpc" -eq "$s_grpc" ] || fail "replica $((r + 1)): nginx sent $a_grpc ScoreCohort streams, its /metrics counts $s_grpc"
  [ "$s_rest" -gt 0 ] && [ "$s_grpc" -gt 0 ] || fail "replica $((r + 1)) got no traffic"
  echo "ok: replica $((r + 1)): /metrics counts $s_rest REST IdentifySystem and $s_grpc ScoreCohort = what nginx sent it"
  rest_sum=$((rest_sum + s_rest)); grpc_sum=$((grpc_sum + s_grpc))
done
victim_rest_attempts=$(attempts /v1:identifySystem "$victim_rest")
victim_before=$(awk '$1 ~ /^balance_requests_total\{transport="rest",method="IdentifySystem"/ { s += $2 } END { print s + 0 }' \
  "$work/victim-before-kill.prom")
[ "$victim_before" -le "$victim_rest_attempts" ] || fail "replica 2 counted $victim_before REST calls before the kill, nginx sent it only $victim_rest_attempts"
rest_lines=$(grep -cF '"POST /v1:identifySystem ' "$work/lb/log/access.log" || true)
rest_ok=$(grep -F '"POST /v1:identifySystem ' "$work/lb/log/access.log" | grep -c '" 200 upstream=' || true)
[ "$rest_lines" -eq "$subjects" ] && [ "$rest_ok" -eq "$subjects" ] \
  || fail "nginx logged $rest_lines REST identify calls ($rest_ok with 200) for $subjects subjects"
[ $((rest_sum + victim_rest_attempts)) -ge "$subjects" ] \
  || fail "REST: survivors served $rest_sum + replica 2 got $victim_rest_attempts < $subjects calls"
echo "ok: REST: $subjects calls, each answered 200 once by nginx; survivors served $rest_sum," \
  "replica 2 got $victim_rest_attempts attempts (counted $victim_before before the kill; failed ones retried by nginx)"
echo "ok: gRPC: survivors served $grpc_sum ScoreCohort streams;" \
  "replica 2 got $(attempts /balance.v1.BalanceService/ScoreCohort "$victim_grpc") (broken ones reopened by the client)"
elapsed=$(( $(date +%s) - start_time ))
[ "$elapsed" -lt 300 ] || fail "took $elapsed s (budget 300 s)"
echo "multi-replica test passed in $elapsed s"
