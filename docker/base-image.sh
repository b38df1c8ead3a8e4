#!/usr/bin/env bash
# Offline base images: builds `debian:12` (also tagged `debian:12-slim`,
# the runtime stages' base) locally with debootstrap when no
# container registry is reachable, so `podman build -f docker/Dockerfile`
# finds its FROM image in local storage. With a registry this script is not
# needed (the Dockerfile pulls debian:12 as usual).
#
#   sudo docker/base-image.sh            (podman; ENGINE=docker to use docker)
#
# Idempotent: does nothing when the image already exists. The Debian mirror
# is the one apt on this machine uses (first deb.debian.org-style URI of
# /etc/apt/sources.list*), so no other network access is needed. The image
# is a `--variant=minbase` bookworm (dpkg, apt, coreutils; no systemd), the
# same package set and the same trimming as the registry's debian:12-slim.
set -euo pipefail
engine="${ENGINE:-podman}"
image="${BASE_IMAGE:-debian:12}"
suite=bookworm

slim="${SLIM_IMAGE:-debian:12-slim}"
present() { "$engine" image inspect "$1" >/dev/null 2>&1; }
if present "$image"; then
  echo "$image already present"
  # The runtime stages' FROM: the same minbase tree (see the header).
  present "$slim" || "$engine" tag "$image" "$slim"
  exit 0
fi
[ "$(id -u)" -eq 0 ] || { echo "debootstrap needs root" >&2; exit 1; }
command -v debootstrap >/dev/null || { echo "apt-get install debootstrap" >&2; exit 1; }

# The main-archive URI apt uses: deb822 "URIs:" lines or one-line "deb URI".
mirror="$( { cat /etc/apt/sources.list /etc/apt/sources.list.d/*.list \
               /etc/apt/sources.list.d/*.sources 2>/dev/null || true; } \
  | sed -n -e 's/^URIs: *\([^ ]*\).*/\1/p' -e 's/^deb \(\[[^]]*\] \)\{0,1\}\([^ ]*\).*/\2/p' \
  | awk '!/-security/ { print; exit }')"
[ -n "$mirror" ] || { echo "no Debian mirror found in /etc/apt/sources.list*" >&2; exit 1; }

rootfs="$(mktemp -d /var/tmp/balance-id-rootfs.XXXXXX)"
trap 'rm -rf "$rootfs"' EXIT
echo "debootstrap $suite from $mirror into $rootfs"
debootstrap --variant=minbase "$suite" "$rootfs" "$mirror" >"$rootfs.log" 2>&1 \
  || { tail -n 30 "$rootfs.log" >&2; exit 1; }
rm -f "$rootfs.log"
# What debian:12-slim does: no documentation, manual pages or translations
# now or in packages installed later (dpkg path excludes; copyright files
# stay), no package caches or apt lists in the layer.
cat > "$rootfs/etc/dpkg/dpkg.cfg.d/slim" <<'EXCLUDES'
path-exclude /usr/share/doc/*
path-include /usr/share/doc/*/copyright
path-exclude /usr/share/groff/*
path-exclude /usr/share/info/*
path-exclude /usr/share/lintian/*
path-exclude /usr/share/locale/*
path-exclude /usr/share/man/*
EXCLUDES
cat > "$rootfs/etc/apt/apt.conf.d/docker-clean" <<'APT'
DPkg::Post-Invoke { "rm -f /var/cache/apt/archives/*.deb /var/cache/apt/archives/partial/*.deb /var/cache/apt/*.bin || true"; };
Dir::Cache::pkgcache ""; Dir::Cache::srcpkgcache "";
APT
find "$rootfs/usr/share/doc" -mindepth 1 -not -name copyright -not -type d -delete
find "$rootfs/usr/share/doc" -mindepth 1 -type d -empty -delete
rm -rf "$rootfs"/usr/share/{groff,info,lintian,locale,man}/* \
  "$rootfs"/var/cache/apt/archives/*.deb "$rootfs"/var/cache/apt/*.bin "$rootfs"/var/lib/apt/lists/*
tar -C "$rootfs" -c . | "$engine" import \
  --change 'CMD ["bash"]' --change 'ENV PATH=/usr/local/sbin:/usr/local/bin:/usr/sbin:/usr/bin:/sbin:/bin' \
  - "$image"
"$engine" tag "$image" "$slim"
"$engine" image inspect "$image" --format '{{.Id}} {{.Size}}' || true
