#!/usr/bin/env bash
# Starts balance-id-server on free ports with a temporary cache, runs
# scripts/grpcurl-smoke.sh against it, then (when given) the balance-id client,
# and stops the server with SIGTERM, which must exit 0.
#   run_smoke.sh REPO_DIR SERVER_BINARY [BALANCE_ID_BINARY]
set -euo pipefail
repo="$1"; server="$2"; cli="${3:-}"
work="$(mktemp -d)"
server_pid=""
cleanup() {
  if [ -n "$server_pid" ] && kill -0 "$server_pid" 2>/dev/null; then
    kill -TERM "$server_pid" 2>/dev/null || true
    wait "$server_pid" 2>/dev/null || true
  fi
  rm -rf "$work"
}
trap cleanup EXIT
fail() { echo "FAIL: $*" >&2; echo "--- server log ---" >&2; tail -n 40 "$work/server.log" >&2 || true; exit 1; }

"$server" --rest-addr 127.0.0.1:0 --grpc-addr 127.0.0.1:0 \
  --cache "$work/var/cache.sqlite" --ports-file "$work/ports.json" >"$work/server.log" 2>&1 &
server_pid=$!
for _ in $(seq 1 300); do
  [ -s "$work/ports.json" ] && break
  kill -0 "$server_pid" 2>/dev/null || fail "server exited during start-up"
  sleep 0.1
done
[ -s "$work/ports.json" ] || fail "server did not write its ports within 30 s"
grpc_port="$(sed -n 's/.*"grpc": *\([0-9]*\).*/\1/p' "$work/ports.json")"
rest_port="$(sed -n 's/.*"rest": *\([0-9]*\).*/\1/p' "$work/ports.json")"
[ -n "$grpc_port" ] && [ -n "$rest_port" ] || fail "cannot parse $(cat "$work/ports.json")"
echo "server up: gRPC $grpc_port, REST $rest_port"

BALANCE_ID_FORCE_PY=1 bash "$repo/scripts/grpcurl-smoke.sh" "127.0.0.1:$grpc_port" || fail "grpcurl-smoke.sh"

if [ -n "$cli" ]; then
  # A two-channel AR(1) recording in the BDS text layout (tab-separated,
  # header with units, time column at 100 Hz), 3 trials.
  for k in 1 2 3; do
    awk -v seed=$((k * 7919)) 'BEGIN {
      print "Time[s]\tx[cm]\ty[cm]"; x = 0; y = 0;
      for (t = 1; t <= 1500; t++) {
        seed = (seed * 1103515245 + 12345) % 2147483648; u = seed / 2147483648 - 0.5;
        seed = (seed * 1103515245 + 12345) % 2147483648; v = seed / 2147483648 - 0.5;
        x = 0.9 * x + u; y = 0.5 * y + 0.2 * x + v;
        printf "%.2f\t%.6f\t%.6f\n", t * 0.01, x, y;
      }
    }' > "$work/trial$k.txt"
  done
  trials=("$work/trial1.txt" "$work/trial2.txt" "$work/trial3.txt")
  out="$("$cli" --grpc "127.0.0.1:$grpc_port" --csv identify --estimator ols "${trials[@]}")" || fail "balance-id identify over gRPC"
  grep -q "^metadata.cache,CACHE_STATUS_MISS$" <<<"$out" || { echo "$out"; fail "first identify was not a cache miss"; }
  grep -q "^diagnostics.sample_count,4500$" <<<"$out" || { echo "$out"; fail "identify sample count"; }
  echo "ok: balance-id identify over gRPC (cache miss)"
  out2="$("$cli" --rest "http://127.0.0.1:$rest_port" --csv identify --estimator ols "${trials[@]}")" || fail "identify over REST"
  grep -q "^metadata.cache,CACHE_STATUS_HIT$" <<<"$out2" || { echo "$out2"; fail "same request over REST was not a cache hit"; }
  # Same numbers over both transports (the cache key ignores the transport).
  [ "$(grep '^closed_loop' <<<"$out")" = "$(grep '^closed_loop' <<<"$out2")" ] || fail "gRPC and REST answers differ"
  echo "ok: balance-id identify over REST (cache hit, same A)"
  out3="$("$cli" --rest "http://127.0.0.1:$rest_port" --rest-json --json identify --bypass-cache --estimator ols "${trials[@]}")" || fail "identify REST JSON"
  grep -q '"closedLoop"' <<<"$out3" || fail "identify --json output"
  echo "ok: balance-id REST+JSON --json"
  set +e
  "$cli" --grpc "127.0.0.1:$grpc_port" identify --lag 5000 "${trials[0]}" >/dev/null 2>"$work/err.txt"
  code=$?
  set -e
  [ "$code" -eq 2 ] && grep -q "INVALID_ARGUMENT" "$work/err.txt" || { cat "$work/err.txt"; fail "too-large lag should give INVALID_ARGUMENT (exit 2), got $code"; }
  echo "ok: balance-id reports INVALID_ARGUMENT (exit 2)"

  printf 'pseudonym,trials\nsubject-a,trial1.txt;trial2.txt\nsubject-b,trial3.txt\nsubject-c,missing.txt\n' > "$work/manifest.csv"
  set +e
  "$cli" --grpc "127.0.0.1:$grpc_port" cohort --manifest "$work/manifest.csv" --out "$work/cohort" \
    --window 2 --estimator ols --progress lines >"$work/cohort.out" 2>"$work/cohort.log"
  code=$?
  set -e
  [ "$code" -eq 1 ] || { cat "$work/cohort.log"; fail "cohort with one unreadable subject should exit 1, got $code"; }
  [ "$(grep -c '"status":"ok"' "$work/cohort/journal.jsonl")" -eq 2 ] || { cat "$work/cohort/journal.jsonl"; fail "cohort: expected 2 ok subjects"; }
  grep -q '^subject-c,,error,INVALID_INPUT' "$work/cohort/summary.csv" || { cat "$work/cohort/summary.csv"; fail "cohort: missing error row for subject-c"; }
  if grep -q "subject-" "$work/cohort.log"; then fail "cohort log mentions subject ids"; fi
  echo "ok: balance-id cohort scored 2 subjects, reported 1 input error"
  # Resume: the two finished subjects are skipped; the failed one is retried.
  printf 'pseudonym,trials\nsubject-a,trial1.txt;trial2.txt\nsubject-b,trial3.txt\nsubject-c,trial1.txt\n' > "$work/manifest.csv"
  "$cli" --grpc "127.0.0.1:$grpc_port" cohort --manifest "$work/manifest.csv" --out "$work/cohort" \
    --estimator ols --progress lines >"$work/cohort2.out" 2>"$work/cohort2.log" || { cat "$work/cohort2.log"; fail "resumed cohort"; }
  grep -q "^skipped *2$" "$work/cohort2.out" || { cat "$work/cohort2.out"; fail "resume did not skip finished subjects"; }
  [ "$(grep -c ',ok,' "$work/cohort/summary.csv")" -eq 3 ] || fail "cohort: expected 3 ok rows after resume"
  echo "ok: balance-id cohort resumes"
fi


kill -TERM "$server_pid"
set +e
wait "$server_pid"
code=$?
set -e
server_pid=""
[ "$code" -eq 0 ] || fail "server exited with $code after SIGTERM"
if grep -q "subject-" "$work/server.log"; then fail "server log mentions subject ids"; fi
echo "ok: server stopped cleanly on SIGTERM"
