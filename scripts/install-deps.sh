#!/usr/bin/env bash
# Installs every Debian 12 package the project needs to build, test and run (as root).
# Idempotent: packages already present are skipped by apt.
set -euo pipefail
PKGS=(build-essential cmake pkg-config ninja-build
      libembree-dev libtbb-dev libfftw3-dev libtinygltf-dev nlohmann-json3-dev
      catch2 libopenexr-dev libopenimageio-dev libhdf5-dev libcli11-dev libmatio-dev zlib1g-dev
      python3-numpy python3-h5py python3-matplotlib python3-yaml
      pybind11-dev python3-dev python3-pytest
      python3-torch
      openmpi-bin libopenmpi-dev)
missing=()
for p in "${PKGS[@]}"; do dpkg -s "$p" >/dev/null 2>&1 || missing+=("$p"); done
if [ ${#missing[@]} -gt 0 ]; then
  if [ "$(id -u)" -ne 0 ]; then echo "error: need root to install: ${missing[*]}" >&2; exit 2; fi
  export DEBIAN_FRONTEND=noninteractive
  apt-get update -qq
  apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi
