#!/usr/bin/env bash
# Installs every Debian package Omni-LIVO needs. Idempotent: does nothing when all are present.
set -euo pipefail

PKGS=(
  build-essential cmake pkg-config git
  libeigen3-dev libopencv-dev libpcl-dev
  libmujoco-dev libosmesa6-dev libembree-dev
  libgtest-dev libgmock-dev librapidcheck-dev libbenchmark-dev
  libyaml-cpp-dev libcli11-dev nlohmann-json3-dev
  librosbag-storage-dev libsensor-msgs-dev libament-index-cpp-dev libboost-filesystem-dev
  python3-rosbag python3-matplotlib python3-numpy
  clang libclang-rt-14-dev clang-format
)

missing=()
for p in "${PKGS[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

if [ ${#missing[@]} -eq 0 ]; then
  echo "install-deps: all ${#PKGS[@]} packages present"
  exit 0
fi

echo "install-deps: installing ${#missing[@]} missing packages: ${missing[*]}"
SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
echo "install-deps: done"
