#!/usr/bin/env bash
# Renders docker/nginx/balance-id-lb.conf.in into an nginx.conf.
#
#   render-conf.sh OUT_FILE REST_LISTEN GRPC_LISTEN RUN_DIR ERROR_LOG ACCESS_LOG REPLICA...
#
# RUN_DIR holds the pid file and nginx's temp directories; ERROR_LOG and
# ACCESS_LOG are files (or /dev/stderr, /dev/stdout in a container).
# REPLICA is HOST:REST_PORT:GRPC_PORT, e.g. 127.0.0.1:41001:41002 or
# balance-id-1:8080:50051. Each replica is a `server` line in both upstreams
# with max_fails=1 fail_timeout=5s: one refused or reset connection takes
# it out of the rotation for 5 s. The `user` directive is `root` when run as
# root (CI), so the workers can write the temp directories the master
# created; as any other user nginx runs its workers as that user.
set -euo pipefail
[ $# -ge 7 ] || { sed -n '2,14p' "$0" >&2; exit 2; }
out="$1"; rest_listen="$2"; grpc_listen="$3"; run_dir="$4"; error_log="$5"; access_log="$6"; shift 6
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
template="${BALANCE_ID_LB_TEMPLATE:-$here/balance-id-lb.conf.in}"

rest_servers=""; grpc_servers=""
for replica in "$@"; do
  IFS=: read -r host rest_port grpc_port <<<"$replica"
  [ -n "$host" ] && [ -n "$rest_port" ] && [ -n "$grpc_port" ] \
    || { echo "render-conf.sh: replica '$replica' is not HOST:REST_PORT:GRPC_PORT" >&2; exit 2; }
  rest_servers+="    server $host:$rest_port max_fails=1 fail_timeout=5s;"$'\n'
  grpc_servers+="    server $host:$grpc_port max_fails=1 fail_timeout=5s;"$'\n'
done
user_directive="# (not root: workers run as the invoking user)"
[ "$(id -u)" -ne 0 ] || user_directive="user root;"

mkdir -p "$run_dir" "$(dirname "$out")"
awk -v rest="${rest_servers%$'\n'}" -v grpc="${grpc_servers%$'\n'}" \
    -v rest_listen="$rest_listen" -v grpc_listen="$grpc_listen" \
    -v run_dir="$run_dir" -v error_log="$error_log" -v access_log="$access_log" -v user="$user_directive" '
  $0 == "@REST_SERVERS@" { print rest; next }
  $0 == "@GRPC_SERVERS@" { print grpc; next }
  $0 == "@USER_DIRECTIVE@" { print user; next }
  { gsub(/@REST_LISTEN@/, rest_listen); gsub(/@GRPC_LISTEN@/, grpc_listen);
    gsub(/@RUN_DIR@/, run_dir); gsub(/@ERROR_LOG@/, error_log); gsub(/@ACCESS_LOG@/, access_log); print }
' "$template" > "$out"
if grep -q '@[A-Z_]*@' "$out"; then
  echo "render-conf.sh: unfilled fields in $out:" >&2; grep -n '@[A-Z_]*@' "$out" >&2; exit 1
fi
