#!/usr/bin/env bash
# End-to-end container check (minutes; not part of CI): offline base image if
# missing -> image build -> one container, health, gRPC smoke test and one
# REST call -> podman-compose with 3 replicas behind nginx -> a cohort through
# the balancer with the image's `balance-id cohort` -> down. Prints a
# summary (times, image sizes) at the end. Then the Kubernetes manifests
# under `podman kube play` with the smoke test against the pod.
#
#   sudo scripts/container-check.sh [SUBJECTS=200]
# Environment: ENGINE (podman), COMPOSE (podman-compose), SKIP_BUILD=1 (use
# the existing images), CCACHE_HOST_DIR (a host ccache directory to build
# with, see docker/Dockerfile), LB_REST_PORT / LB_GRPC_PORT (18080 / 18051).
set -euo pipefail
repo="${REPO:-$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)}"
subjects="${1:-200}"
engine="${ENGINE:-podman}"
compose=(${COMPOSE:-podman-compose} -f "$repo/docker/compose.yaml")
export LB_REST_PORT="${LB_REST_PORT:-18080}" LB_GRPC_PORT="${LB_GRPC_PORT:-18051}"
image=localhost/balance-id:latest
lb_image=localhost/balance-id-lb:latest
name="balance-id-check-$$"
work="$(mktemp -d)"
summary=()
note() { summary+=("$*"); echo "== $*"; }
cleanup() {
  "$engine" rm -f "$name" >/dev/null 2>&1 || true
  [ -z "${compose_up:-}" ] || "${compose[@]}" down -v >/dev/null 2>&1 || true
  [ -z "${kube_up:-}" ] || "$engine" kube down "$work/kube.yaml" >/dev/null 2>&1 || true
  [ -z "${token_created:-}" ] || rm -f "$repo/docker/token.txt"
  rm -rf "$work"
}
trap cleanup EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }
now() { date +%s.%N; }
since() { awk -v a="$1" -v b="$(now)" 'BEGIN { printf "%.1f", b - a }'; }
size_mb() { "$engine" image inspect "$1" --format '{{.Size}}' | awk '{ printf "%.1f MB", $1 / 1e6 }'; }
# wait_healthy CONTAINER SECONDS: runs the image's HEALTHCHECK until it passes.
wait_healthy() {
  local t0; t0="$(now)"
  for _ in $(seq 1 "$2"); do
    "$engine" healthcheck run "$1" >/dev/null 2>&1 && { echo "$(since "$t0")"; return 0; }
    sleep 1
  done
  "$engine" logs --tail 20 "$1" >&2 || true
  return 1
}

# 1. Base image (debootstrap when no registry).
t0="$(now)"
bash "$repo/docker/base-image.sh"
note "base image debian:12: $(size_mb debian:12) ($(since "$t0") s, 0 when present)"

# 2. Build (server + CLI image, load-balancer image).
if [ -z "${SKIP_BUILD:-}" ]; then
  cache_args=()
  [ -z "${CCACHE_HOST_DIR:-}" ] || cache_args=(-v "$CCACHE_HOST_DIR:/ccache" --build-arg CCACHE_DIR=/ccache)
  t0="$(now)"
  nice -n 10 "$engine" build --format docker "${cache_args[@]}" -f "$repo/docker/Dockerfile" -t "$image" "$repo" \
    2>&1 | tee "$work/build.log" | grep -E '^(STEP|COMMIT)|Hits|Misses|^lib|^\[[0-9]+/[0-9]+\] Linking' || true
  [ "${PIPESTATUS[0]}" -eq 0 ] || { tail -n 30 "$work/build.log"; fail "image build"; }
  note "image build: $(since "$t0") s"
  t0="$(now)"
  nice -n 10 "$engine" build --format docker -f "$repo/docker/nginx/Dockerfile" -t "$lb_image" "$repo" \
    >"$work/build-lb.log" 2>&1 || { tail -n 30 "$work/build-lb.log"; fail "lb image build"; }
  note "lb image build: $(since "$t0") s"
fi
note "image $image: $(size_mb "$image"); $lb_image: $(size_mb "$lb_image")"
note "runtime packages: $("$engine" run --rm --entrypoint /bin/sh "$image" -c 'dpkg-query -W -f="\${Package}\n" | wc -l') installed"

# 3. One container: health, gRPC smoke test, one REST call.
"$engine" run -d --name "$name" -p 127.0.0.1::8080 -p 127.0.0.1::50051 \
  -v "$name-cache:/var/lib/balance-id" "$image" >/dev/null
rest_port="$("$engine" port "$name" 8080/tcp | sed 's/.*://')"
grpc_port="$("$engine" port "$name" 50051/tcp | sed 's/.*://')"
healthy_after="$(wait_healthy "$name" 60)" || fail "container did not become healthy"
note "container healthy after $healthy_after s (REST $rest_port, gRPC $grpc_port); user $("$engine" exec "$name" id -u)"
BALANCE_ID_FORCE_PY=1 bash "$repo/scripts/grpcurl-smoke.sh" "127.0.0.1:$grpc_port" | tail -n 1
note "grpcurl-smoke.sh against the container: passed"
out="$(curl -fsS -X POST -H 'Content-Type: application/json' "http://127.0.0.1:$rest_port/v1:identifySystem" \
  --data '{"recording": {"channelCount": 1, "samplePeriodS": 0.01, "trials": [{"data": [0.1, 0.3, -0.2, 0.4, 0.0, -0.1, 0.2, 0.5, -0.3, 0.1, 0.2, -0.4]}]}, "estimator": "ESTIMATOR_OLS"}')" \
  || fail "REST identifySystem"
grep -q '"closedLoop"' <<<"$out" || fail "REST identifySystem answer: $out"
note "REST POST /v1:identifySystem against the container: 200 with closedLoop"
"$engine" stop -t 30 "$name" >/dev/null
note "container stop (SIGTERM): exit code $("$engine" inspect "$name" --format '{{.State.ExitCode}}')"
"$engine" rm -f "$name" >/dev/null; "$engine" volume rm -f "$name-cache" >/dev/null

# 4. Three replicas behind nginx.
if [ ! -s "$repo/docker/token.txt" ]; then
  head -c 32 /dev/urandom | od -An -tx1 | tr -d ' \n' > "$repo/docker/token.txt"; token_created=1
fi
t0="$(now)"
compose_up=1
"${compose[@]}" up -d >"$work/compose.log" 2>&1 || { tail -n 30 "$work/compose.log"; fail "podman-compose up"; }
for _ in $(seq 1 90); do
  curl -fsS "http://127.0.0.1:$LB_REST_PORT/readyz" >/dev/null 2>&1 && break
  sleep 1
done
curl -fsS "http://127.0.0.1:$LB_REST_PORT/readyz" >/dev/null || { "${compose[@]}" logs >&2 || true; fail "balancer /readyz"; }
note "podman-compose up: balancer ready after $(since "$t0") s; $("${compose[@]}" ps 2>/dev/null | grep -cE '_balance-id-[123]_[0-9]+') replicas"
BALANCE_ID_TOKEN_FILE="$repo/docker/token.txt" BALANCE_ID_FORCE_PY=1 \
  bash "$repo/scripts/grpcurl-smoke.sh" "127.0.0.1:$LB_GRPC_PORT" | tail -n 1
note "grpcurl-smoke.sh through the balancer (with token): passed"

# 5. A cohort through the balancer, scored by the image's CLI.
bash "$repo/scripts/make-sway-cohort.sh" "$work/cohort" "$subjects" 5 9000
chmod -R a+rX "$work"; mkdir -m 777 "$work/out"
t0="$(now)"
"$engine" run --rm --network host -v "$work:/data:z" -v "$repo/docker/token.txt:/run/token:ro,z" --entrypoint balance-id \
  "$image" --grpc "127.0.0.1:$LB_GRPC_PORT" --token-file /run/token cohort --manifest /data/cohort/manifest.csv \
  --out /data/out --progress none > "$work/cohort.out" 2>&1 || { cat "$work/cohort.out"; fail "cohort through the balancer"; }
ok_rows=$(grep -c ',ok,' "$work/out/summary.csv" || true)
[ "$ok_rows" -eq "$subjects" ] || fail "cohort: $ok_rows of $subjects ok"
note "cohort through the balancer: $subjects subjects x 5 x 9000 x 2 channels, $ok_rows ok in $(since "$t0") s"
per_replica=""
for r in 1 2 3; do
  c="$("$engine" ps --format '{{.Names}}' | grep -m1 -E "_balance-id-${r}_[0-9]+$" || true)"
  n="$("$engine" logs "$c" 2>&1 | grep -c 'method=ScoreCohort' || true)"
  per_replica+=" balance-id-$r:$n"
done
note "ScoreCohort streams per replica (access log):$per_replica"
"${compose[@]}" down -v >"$work/down.log" 2>&1; compose_up=""
note "podman-compose down: done"

# 6. The Kubernetes manifests under podman kube play: the ConfigMap and the
#    Deployment as written, with two changes podman 4.3 needs: the Secret
#    volume becomes a host directory holding the same key (kube play
#    crashes on secret volumes: nil pointer in VolumeFromSecret), and the
#    containerPorts go (kube play publishes them on the host, so three pods
#    collide on 8080); each pod is reached on its own IP instead. Podman has
#    no Services, HPA or PDB.
kube="$work/kube.yaml"
mkdir -p "$work/kube-secret"
sed -n 's/^ *token: *"\(.*\)"/\1/p' "$repo/docker/k8s/secret.yaml" > "$work/kube-secret/token"
chmod -R a+rX "$work/kube-secret"
{ cat "$repo/docker/k8s/configmap.yaml"; echo "---"; cat "$repo/docker/k8s/deployment.yaml"; } \
  | sed -e "s|secret: {secretName: balance-id-token.*}|hostPath: {path: $work/kube-secret, type: Directory}|" \
        -e '/^ *ports:$/d' -e '/containerPort:/d' > "$kube"
t0="$(now)"
"$engine" kube play --replace "$kube" >"$work/kube.log" 2>&1 || { cat "$work/kube.log"; fail "podman kube play"; }
kube_up=1
pods=($("$engine" pod ps --format '{{.Name}}' | grep '^balance-id-pod' | sort))
[ ${#pods[@]} -gt 0 ] || fail "kube play: no balance-id pod"
ips=()
for pod in "${pods[@]}"; do
  c="$pod-balance-id-server"
  ip="$("$engine" inspect "$c" --format '{{range .NetworkSettings.Networks}}{{.IPAddress}}{{end}}')"
  for _ in $(seq 1 60); do curl -fsS "http://$ip:8080/readyz" >/dev/null 2>&1 && break; sleep 1; done
  curl -fsS "http://$ip:8080/readyz" >/dev/null || { "$engine" logs "$c" | tail >&2; fail "pod $pod ($ip) not ready"; }
  ips+=("$ip")
done
note "podman kube play: ${#pods[@]} pods (Deployment replicas) ready after $(since "$t0") s at ${ips[*]}; user $("$engine" exec "${pods[0]}-balance-id-server" id -u)"
BALANCE_ID_TOKEN_FILE="$work/kube-secret/token" BALANCE_ID_FORCE_PY=1 bash "$repo/scripts/grpcurl-smoke.sh" "${ips[0]}:50051" | tail -n 1
note "grpcurl-smoke.sh against pod ${pods[0]} (token from the Secret's key): passed"
"$engine" kube down "$kube" >/dev/null 2>&1; kube_up=""
note "podman kube down: done"

echo
echo "container-check summary ($(date -u '+%Y-%m-%d %H:%M UTC'), $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | sed 's/^ //'), $(nproc) CPUs)"
printf '  %s\n' "${summary[@]}"
