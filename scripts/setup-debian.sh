#!/usr/bin/env bash
# Installs the Debian 12 packages smurf builds against. Safe to run again: it only asks
# apt-get for packages that are missing. Needs root (or sudo) when something is missing.
set -euo pipefail

packages=(
  build-essential cmake pkg-config ccache
  libglm-dev libeigen3-dev libtbb-dev libcli11-dev
  libopenmesh-dev libembree-dev libopenimageio-dev zlib1g-dev libexpat1-dev
  libgdcm-dev  # DICOM series (optional at build time)
  libopenvdb-dev libboost-dev  # OpenVDB grids (optional at build time; its headers need boost's)
  nlohmann-json3-dev libgtest-dev libbenchmark-dev
  librsvg2-bin  # rsvg-convert: the line-art tests render the SVG they write
  pybind11-dev python3-dev python3-numpy python3-pytest  # the Python module and its tests
  python3-matplotlib python3-distributed  # its examples (a plot; frames over a Dask cluster)
)

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done

if [ ${#missing[@]} -eq 0 ]; then
  exit 0
fi

echo "smurf setup: installing ${missing[*]}" >&2
sudo_cmd=()
if [ "$(id -u)" -ne 0 ]; then
  command -v sudo >/dev/null || { echo "smurf setup: need root or sudo to install ${missing[*]}" >&2; exit 1; }
  sudo_cmd=(sudo)
fi
export DEBIAN_FRONTEND=noninteractive
"${sudo_cmd[@]}" apt-get update -q
"${sudo_cmd[@]}" apt-get install -y -q --no-install-recommends "${missing[@]}"
