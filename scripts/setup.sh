#!/usr/bin/env bash
# Installs every Debian 12 package drivecal needs to build, test and run.
# Idempotent: installs only what is missing; runs apt-get update only when needed.
set -euo pipefail

packages=(
  # toolchain
  build-essential cmake ninja-build pkg-config git clang-format clang-tidy
  clang-14 libclang-rt-14-dev
  # libraries (see docs/architecture.md for why each is there)
  libeigen3-dev libceres-dev libnlopt-cxx-dev libopencv-dev libcli11-dev
  libhdf5-dev hdf5-tools nlohmann-json3-dev libasio-dev libfftw3-dev
  libplplot-dev plplot-driver-cairo libreadline-dev libssl-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  # independent oracles for tests and terminal tests
  python3 python3-numpy python3-scipy python3-h5py python3-pytest tmux gettext
)

missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

sudo_cmd=()
if [[ $(id -u) -ne 0 ]] && command -v sudo >/dev/null; then
  sudo_cmd=(sudo)
fi
export DEBIAN_FRONTEND=noninteractive
have_lists() { compgen -G "/var/lib/apt/lists/*_Packages*" >/dev/null; }

if ((${#missing[@]} == 0)); then
  echo "setup: all ${#packages[@]} packages present"
  # The package test (tests/install) resolves the .debs' Depends against the apt indices; an
  # image that ships without them gets them once (a failure is reported, not fatal here).
  if ! have_lists; then
    echo "setup: no apt package lists: apt-get update"
    "${sudo_cmd[@]}" apt-get update -q || echo "setup: apt-get update failed" >&2
  fi
  exit 0
fi

echo "setup: installing ${#missing[@]} missing packages: ${missing[*]}"
if [[ $(id -u) -ne 0 ]] && ((${#sudo_cmd[@]} == 0)); then
  echo "setup: need root or sudo to install packages" >&2
  exit 1
fi
# Update the package lists when they are absent or older than a day, or when an install fails.
lists_age=$(( $(date +%s) - $(stat -c %Y /var/lib/apt/lists 2>/dev/null || echo 0) ))
if [[ ! -d /var/lib/apt/lists/partial ]] || (( lists_age > 86400 )) ||
   ! have_lists; then
  "${sudo_cmd[@]}" apt-get update -q
fi
if ! "${sudo_cmd[@]}" apt-get install -y -q --no-install-recommends "${missing[@]}"; then
  "${sudo_cmd[@]}" apt-get update -q
  "${sudo_cmd[@]}" apt-get install -y -q --no-install-recommends "${missing[@]}"
fi
echo "setup: done"
