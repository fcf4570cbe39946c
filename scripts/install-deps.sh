#!/usr/bin/env bash
# Install the Debian packages chemopost needs, if any are missing.
# Idempotent and quiet when everything is there; needs root to install.
set -euo pipefail
pkgs=(gcc make cmake pkg-config libfftw3-dev libhdf5-dev zlib1g-dev libinih-dev
      python3-matplotlib python3-h5py python3-numpy libopenmpi-dev openmpi-bin)
missing=()
for p in "${pkgs[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
[ ${#missing[@]} -eq 0 ] && exit 0
echo "chemopost: installing missing Debian packages: ${missing[*]}"
if [ "$(id -u)" -ne 0 ]; then
  if command -v sudo >/dev/null 2>&1; then SUDO=sudo; else
    echo "chemopost: run as root (or install sudo) to install: ${missing[*]}" >&2
    exit 1
  fi
else SUDO=""; fi
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
