# nginx load balancer in front of balance-id-server replicas (Debian's
# nginx-light on the same base image as the server). The configuration is
# rendered at start from balance-id-lb.conf.in, the template the CI
# multi-replica test runs nginx with (tests/deploy/).
#
#   podman build --format docker -f docker/nginx/Dockerfile -t balance-id-lb .   (repo root)
#   podman run balance-id-lb HOST:REST_PORT:GRPC_PORT ...
ARG RUNTIME_IMAGE=debian:12-slim
FROM ${RUNTIME_IMAGE}
ENV DEBIAN_FRONTEND=noninteractive
RUN apt-get update \
 && apt-get install -y --no-install-recommends nginx-light \
 && rm -rf /var/lib/apt/lists/*
COPY docker/nginx/balance-id-lb.conf.in docker/nginx/render-conf.sh docker/nginx/run-lb.sh /etc/balance-id-lb/
USER www-data
EXPOSE 8080 50051
HEALTHCHECK --interval=10s --timeout=3s --start-period=5s --retries=3 \
  CMD ["/bin/bash", "-c", "exec 3<>/dev/tcp/127.0.0.1/8080 && printf 'GET /lb-healthz HTTP/1.0\\r\\n\\r\\n' >&3 && head -n1 <&3 | grep -q ' 200 '"]
ENTRYPOINT ["/etc/balance-id-lb/run-lb.sh"]
