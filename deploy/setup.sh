#!/usr/bin/env bash
# Installs every package K10 needs on Debian 12 (idempotent; root or sudo), then configures and
# builds into build/. Usage: deploy/setup.sh [--no-build]
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"

packages=(
  build-essential cmake pkg-config git
  libzmq3-dev cppzmq-dev capnproto libcapnp-dev
  libglfw3-dev libgl-dev libegl-dev libgl1-mesa-dri
  libspdlog-dev libfmt-dev doctest-dev libbenchmark-dev
  libcli11-dev nlohmann-json3-dev libpng-dev zlib1g-dev libxxhash-dev liblz4-dev libzstd-dev
  libsodium-dev
  libniftiio-dev libznz-dev libnifti2-dev
  povray xvfb xdotool xauth imagemagick tcpdump
  povray xvfb xdotool xauth imagemagick libimgui-dev ffmpeg
  clang-14 libclang-rt-14-dev ccache
  python3 python3-scipy python3-numpy python3-matplotlib
  openssh-client openssh-server slurm-wlm munge iproute2
)

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  sudo_cmd=""
  [ "$(id -u)" -ne 0 ] && sudo_cmd="sudo"
  echo "setup: installing ${missing[*]}"
  export DEBIAN_FRONTEND=noninteractive
  $sudo_cmd apt-get update -qq
  $sudo_cmd apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi

if [ "${1:-}" != "--no-build" ]; then
  cmake -S "$here" -B "$here/build" -DCMAKE_BUILD_TYPE=Release
  cmake --build "$here/build" -j2
fi
