#!/usr/bin/env bash
# Installs the Debian 12 packages balance-id builds, tests and runs with.
# The one package list of the project: the README, CI and the container
# image's build stage (docker/Dockerfile) all install from here.
#
#   scripts/install-deps.sh              everything: build, tests, benchmarks, tools
#   scripts/install-deps.sh --build-only what building balance-id-server and
#                                        the balance-id CLI needs (no tests)
#   scripts/install-deps.sh --list [--build-only]   print the packages, install nothing
#
# Idempotent: skips apt entirely when everything is already installed.
set -euo pipefail
build_packages=(
  build-essential cmake ninja-build pkg-config git ccache
  libeigen3-dev libceres-dev libboost-dev
  libgrpc++-dev protobuf-compiler-grpc libprotobuf-dev protobuf-compiler
  libsqlite3-dev libssl-dev libxxhash-dev
  nlohmann-json3-dev libsimdjson-dev libcpp-httplib-dev libcli11-dev
)
# Tests, benchmarks and the scripts: GoogleTest/benchmark, the sqlite3
# shell, grpcurl's stand-in (python3-grpcio, grpc-proto), load generator,
# numpy baselines, headless chromium for the HTML report, nginx-light and
# python3-yaml for the deployment tests (tests/deploy/), clang with
# libFuzzer for the fuzz smoke (scripts/fuzz-smoke.sh).
test_packages=(
  sqlite3
  libgtest-dev libgmock-dev libbenchmark-dev
  python3-grpcio python3-protobuf grpc-proto wrk curl
  python3-numpy python3-yaml
  chromium
  nginx-light
  clang libclang-rt-14-dev
)
build_only=false; list=false
for arg in "$@"; do
  case "$arg" in
    --build-only) build_only=true ;;
    --list) list=true ;;
    *) echo "install-deps.sh: unknown argument '$arg' (--build-only, --list)" >&2; exit 2 ;;
  esac
done
packages=("${build_packages[@]}")
$build_only || packages+=("${test_packages[@]}")
if $list; then
  printf '%s\n' "${packages[@]}"
  exit 0
fi
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -eq 0 ]; then
  exit 0
fi
SUDO=""
[ "$(id -u)" -eq 0 ] || SUDO="sudo"
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
