# balance-id server image (Debian 12, multi-stage, non-root).
#
#   docker build -f docker/Dockerfile -t balance-id .      (from the repo root)
#   docker run --rm -p 8080:8080 -p 50051:50051 -v balance-id-cache:/var/lib/balance-id balance-id
#
# Stage 1 builds with the same scripts/install-deps.sh as a developer
# machine; stage 2 installs only the Debian packages that own the shared
# libraries the binaries actually link (computed with ldd + dpkg -S, not a
# hand-kept list), so the runtime image has no compiler or headers.
FROM debian:12 AS build
ENV DEBIAN_FRONTEND=noninteractive
WORKDIR /src
COPY scripts/install-deps.sh scripts/install-deps.sh
RUN bash scripts/install-deps.sh && rm -rf /var/lib/apt/lists/*
COPY . .
RUN cmake -S . -B /build -DCMAKE_BUILD_TYPE=Release \
      -DBALANCE_ID_BUILD_TESTS=OFF -DBALANCE_ID_BUILD_BENCH=OFF \
 && cmake --build /build -j"$(nproc)" \
      --target balance-id-server balance-id \
 && mkdir -p /out/bin \
 && cp /build/server/balance-id-server /build/clients/balance-id /out/bin/ \
 && for lib in $(ldd /out/bin/* | awk '/=> \//{print $3}' | sort -u); do \
      real="$(readlink -f "$lib")"; \
      dpkg -S "$lib" 2>/dev/null || dpkg -S "$real" 2>/dev/null \
        || dpkg -S "${real#/usr}" 2>/dev/null || dpkg -S "/usr$real" 2>/dev/null \
        || echo "no-package: $lib" >&2; \
    done | cut -d: -f1 | sort -u > /out/runtime-packages.txt \
 && cat /out/runtime-packages.txt

FROM debian:12-slim AS runtime
ENV DEBIAN_FRONTEND=noninteractive
COPY --from=build /out/runtime-packages.txt /tmp/runtime-packages.txt
RUN apt-get update \
 && apt-get install -y --no-install-recommends curl ca-certificates \
      $(cat /tmp/runtime-packages.txt) \
 && rm -rf /var/lib/apt/lists/* /tmp/runtime-packages.txt \
 && useradd --system --uid 10001 --home-dir /var/lib/balance-id --shell /usr/sbin/nologin balance \
 && mkdir -p /var/lib/balance-id \
 && chown balance:balance /var/lib/balance-id
COPY --from=build /out/bin/ /usr/local/bin/

USER balance
WORKDIR /var/lib/balance-id
# The SQLite result cache; several replicas may share this volume.
VOLUME ["/var/lib/balance-id"]
EXPOSE 8080 50051
# Liveness over REST; /readyz is the readiness probe for orchestrators.
HEALTHCHECK --interval=15s --timeout=3s --start-period=10s --retries=3 \
  CMD curl -fsS http://127.0.0.1:8080/healthz || exit 1
# SIGTERM (docker stop) drains in-flight requests within --grace-seconds.
STOPSIGNAL SIGTERM
ENTRYPOINT ["/usr/local/bin/balance-id-server"]
CMD ["--rest-addr", "0.0.0.0:8080", "--grpc-addr", "0.0.0.0:50051", \
     "--cache", "/var/lib/balance-id/balance-id.sqlite"]
