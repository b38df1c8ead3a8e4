#!/bin/sh
# Entry point of the load-balancer image (docker/Dockerfile, stage `lb`):
# renders balance-id-lb.conf.in for the replicas given as arguments
# (HOST:REST_PORT:GRPC_PORT ...) and runs nginx in the foreground, logs on
# stdout/stderr. Listens on LB_REST_LISTEN (0.0.0.0:8080) and
# LB_GRPC_LISTEN (0.0.0.0:50051).
set -eu
run_dir="${LB_RUN_DIR:-/tmp/balance-id-lb}"
/etc/balance-id-lb/render-conf.sh "$run_dir/nginx.conf" \
  "${LB_REST_LISTEN:-0.0.0.0:8080}" "${LB_GRPC_LISTEN:-0.0.0.0:50051}" \
  "$run_dir" /dev/stderr /dev/stdout "$@"
exec /usr/sbin/nginx -p "$run_dir" -c "$run_dir/nginx.conf" -e /dev/stderr
