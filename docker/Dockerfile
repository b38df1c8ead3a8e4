# balance-id server + CLI image (Debian 12, multi-stage, non-root).
#
#   podman build --format docker -f docker/Dockerfile -t balance-id .      (repo root)
#   podman run --rm -p 127.0.0.1:8080:8080 -p 127.0.0.1:50051:50051 \
#     -v balance-id-cache:/var/lib/balance-id balance-id
#
# `--format docker` keeps HEALTHCHECK (the OCI format has no health check);
# docker build needs no flag. Without a registry, docker/base-image.sh first
# builds debian:12 and debian:12-slim locally with debootstrap.
#
# Stage `build` installs `scripts/install-deps.sh --build-only` (the same
# list the README and CI install) and builds the two binaries; it then
# lists the Debian packages owning the shared libraries they load (ldd +
# dpkg -S), so stage `runtime` installs exactly those: no compiler, headers
# or source in the final image.
ARG BUILD_IMAGE=debian:12
ARG RUNTIME_IMAGE=debian:12-slim

FROM ${BUILD_IMAGE} AS build
ENV DEBIAN_FRONTEND=noninteractive
# The checkout lives where a developer's does (/work/<tree>, build/ inside
# it, Ninja): with ccache's base_dir /work the compiler command lines are
# the same relative paths, so a cache filled by a developer build hits here.
WORKDIR /work/src
COPY scripts/install-deps.sh scripts/install-deps.sh
RUN bash scripts/install-deps.sh --build-only && rm -rf /var/lib/apt/lists/*
COPY . .
# The cache mount keeps ccache's files between builds of this image;
# `podman build -v HOST_CACHE:/ccache --build-arg CCACHE_DIR=/ccache` uses a
# host's cache instead.
ARG CCACHE_DIR=/root/.ccache
# ccache hashes LANG (compiler messages depend on it): C.UTF-8 as on a
# Debian developer machine.
ENV CCACHE_DIR=${CCACHE_DIR} CCACHE_BASEDIR=/work CCACHE_NOHASHDIR=1 \
    CCACHE_STATSLOG=/tmp/ccache-stats.log LANG=C.UTF-8
RUN --mount=type=cache,target=/root/.ccache \
    cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release \
      -DBALANCE_ID_BUILD_TESTS=OFF -DBALANCE_ID_BUILD_BENCH=OFF \
 && cmake --build build -j"$(nproc)" --target balance-id-server balance-id \
 && { ccache --show-log-stats | grep -E 'Hits|Misses' || true; }
RUN mkdir -p /out/bin \
 && strip -o /out/bin/balance-id-server build/server/balance-id-server \
 && strip -o /out/bin/balance-id build/clients/balance-id \
 && for lib in $(ldd /out/bin/* | awk '/=> \//{print $3}' | sort -u); do \
      real="$(readlink -f "$lib")"; \
      dpkg -S "$lib" 2>/dev/null || dpkg -S "$real" 2>/dev/null \
        || dpkg -S "${real#/usr}" 2>/dev/null || dpkg -S "/usr$real" 2>/dev/null \
        || { echo "no package owns $lib" >&2; exit 1; }; \
    done | cut -d: -f1 | sort -u > /out/runtime-packages.txt \
 && cat /out/runtime-packages.txt

FROM ${RUNTIME_IMAGE} AS runtime
ENV DEBIAN_FRONTEND=noninteractive
COPY --from=build /out/runtime-packages.txt /tmp/runtime-packages.txt
RUN apt-get update \
 && apt-get install -y --no-install-recommends $(cat /tmp/runtime-packages.txt) \
 && rm -rf /var/lib/apt/lists/* /tmp/runtime-packages.txt \
 && groupadd --system --gid 10001 balance \
 && useradd --system --uid 10001 --gid 10001 --home-dir /var/lib/balance-id --shell /usr/sbin/nologin balance \
 && mkdir -p /var/lib/balance-id \
 && chown balance:balance /var/lib/balance-id
COPY --from=build /out/bin/ /usr/local/bin/

# Numeric, so Kubernetes' runAsNonRoot can verify it.
USER 10001:10001
WORKDIR /var/lib/balance-id
# The SQLite result cache (a cache: losing it costs recomputation only).
VOLUME ["/var/lib/balance-id"]
EXPOSE 8080 50051
# Liveness over REST GET /healthz with bash's /dev/tcp (no curl in the
# image); GET /readyz or grpc.health.v1 is the readiness probe.
HEALTHCHECK --interval=15s --timeout=3s --start-period=10s --retries=3 \
  CMD ["/bin/bash", "-c", "exec 3<>/dev/tcp/127.0.0.1/8080 && printf 'GET /healthz HTTP/1.0\\r\\n\\r\\n' >&3 && head -n1 <&3 | grep -q ' 200 '"]
# SIGTERM (docker stop) drains in-flight requests within --grace-seconds.
STOPSIGNAL SIGTERM
ENTRYPOINT ["/usr/local/bin/balance-id-server"]
CMD ["--rest-addr=0.0.0.0:8080", "--grpc-addr=0.0.0.0:50051", \
     "--cache=/var/lib/balance-id/balance-id.sqlite"]
