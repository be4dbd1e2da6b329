#!/usr/bin/env bash
# Fetches the real meshes and volumes used by tests and benchmarks from Debian's libcgal-demo
# package (data.tar.gz inside it) into DIR (default: data/ at the top of the repo), laid out as
# ../shared/data is: DIR/meshes/*.off, DIR/volumes/*.inr[.gz]. Then: export K10_DATA=DIR
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
dest="${1:-$here/data}"
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
cd "$work"
apt-get download libcgal-demo
dpkg-deb -x libcgal-demo_*.deb pkg
archive="$(find pkg -name data.tar.gz | head -n 1)"
[ -n "$archive" ] || { echo "fetch-data: data.tar.gz not found in libcgal-demo" >&2; exit 1; }
mkdir -p extract && tar -xzf "$archive" -C extract
mkdir -p "$dest/meshes" "$dest/volumes"
for m in bunny00.off mushroom.off knot.off eight.off double-torus-3-holes.off 3torus.off femur.off; do
  f="$(find extract -path '*meshes*' -name "$m" | head -n 1)"
  [ -n "$f" ] && cp "$f" "$dest/meshes/" || echo "fetch-data: $m not found" >&2
done
for v in liver.inr.gz skull_2.9.inr; do
  f="$(find extract -path '*images*' -name "$v" | head -n 1)"
  [ -n "$f" ] && cp "$f" "$dest/volumes/" || echo "fetch-data: $v not found" >&2
done
echo "fetch-data: data in $dest (export K10_DATA=$dest)"
