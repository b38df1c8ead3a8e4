# Three balance-id-server replicas behind nginx (REST over HTTP/1.1, gRPC
# over HTTP/2), one shared cache volume, bearer auth from a secret.
#
#   openssl rand -hex 32 > docker/token.txt
#   podman-compose -f docker/compose.yaml up -d     (or: docker compose ... up -d)
#   scripts/grpcurl-smoke.sh 127.0.0.1:50051        (BALANCE_ID_TOKEN_FILE=docker/token.txt)
#
# Only the balancer is published: REST 127.0.0.1:8080, gRPC 127.0.0.1:50051
# (LB_REST_PORT, LB_GRPC_PORT choose other host ports).
# The balancer's configuration is docker/nginx/balance-id-lb.conf.in, the
# same file the CI multi-replica test runs nginx with (tests/deploy/).
#
# Cache: the replicas share one named volume, hence one SQLite file. They
# run on one host and one local filesystem, where SQLite's WAL mode and busy
# timeout make concurrent writers safe, and a call retried on another
# replica (after a replica dies) finds the result the first one stored.
# The cache is only a cache: deleting the volume costs recomputation.
x-server: &server
  image: localhost/balance-id:latest
  command:
    - --rest-addr=0.0.0.0:8080
    - --grpc-addr=0.0.0.0:50051
    - --cache=/var/lib/balance-id/balance-id.sqlite
    - --cache-max-mb=512
    - --token-file=/run/secrets/balance_id_token
    - --grace-seconds=20
    - --max-concurrent=2
  volumes:
    - cache:/var/lib/balance-id
  secrets:
    - balance_id_token
  read_only: true          # only the cache volume is writable
  cap_drop: [ALL]
  security_opt: ["no-new-privileges:true"]
  stop_grace_period: 30s   # longer than --grace-seconds
  restart: unless-stopped
  healthcheck:
    test: ["CMD", "/bin/bash", "-c", "exec 3<>/dev/tcp/127.0.0.1/8080 && printf 'GET /readyz HTTP/1.0\\r\\n\\r\\n' >&3 && head -n1 <&3 | grep -q ' 200 '"]
    interval: 10s
    timeout: 3s
    retries: 3
    start_period: 10s
  deploy:
    resources:
      limits: {cpus: "2", memory: 1536M}
      reservations: {cpus: "0.5", memory: 256M}

services:
  balance-id-1:
    <<: *server
    build:
      context: ..
      dockerfile: docker/Dockerfile
  balance-id-2:
    <<: *server
  balance-id-3:
    <<: *server
  lb:
    image: localhost/balance-id-lb:latest
    build:
      context: ..
      dockerfile: docker/nginx/Dockerfile
    command: ["balance-id-1:8080:50051", "balance-id-2:8080:50051", "balance-id-3:8080:50051"]
    depends_on: [balance-id-1, balance-id-2, balance-id-3]
    ports:
      - "127.0.0.1:${LB_REST_PORT:-8080}:8080"
      - "127.0.0.1:${LB_GRPC_PORT:-50051}:50051"
    read_only: true
    tmpfs: [/tmp]
    cap_drop: [ALL]
    security_opt: ["no-new-privileges:true"]
    restart: unless-stopped
    healthcheck:
      test: ["CMD", "/bin/bash", "-c", "exec 3<>/dev/tcp/127.0.0.1/8080 && printf 'GET /lb-healthz HTTP/1.0\\r\\n\\r\\n' >&3 && head -n1 <&3 | grep -q ' 200 '"]
      interval: 10s
      timeout: 3s
      retries: 3
    deploy:
      resources:
        limits: {cpus: "1", memory: 256M}

volumes:
  cache: {}

secrets:
  balance_id_token:
    file: ./token.txt
