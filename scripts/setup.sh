#!/usr/bin/env bash
# Installs every build and test dependency of granmix from Debian 12's apt
# repositories. Idempotent: packages already present are skipped by apt.
set -euo pipefail
packages=(
  build-essential g++ cmake git pkg-config ca-certificates
  libgsl-dev libsundials-dev libeigen3-dev libceres-dev libgoogle-glog-dev
  catch2 libcli11-dev nlohmann-json3-dev libfmt-dev libbenchmark-dev
  libtomlplusplus-dev librandom123-dev
  libopenmpi-dev openmpi-bin
  python3 python3-dev python3-numpy python3-matplotlib pybind11-dev python3-pytest
  python3-nbclient python3-nbformat python3-ipykernel python3-nbconvert
  python3-scipy python3-venv python3-setuptools python3-pip python3-wheel python3-ase python3-gsd python3-h5py libhdf5-dev
)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ "${#missing[@]}" -gt 0 ]; then
  SUDO=""
  [ "$(id -u)" -eq 0 ] || SUDO="sudo"
  export DEBIAN_FRONTEND=noninteractive
  $SUDO apt-get update -y
  $SUDO apt-get install -y --no-install-recommends "${missing[@]}"
fi
