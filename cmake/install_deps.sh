#!/usr/bin/env bash
# Installs the Debian 12 packages octrace builds and tests with, when any is missing. Run as root
# (or with sudo available). Both README commands start here.
set -euo pipefail

packages=(
  build-essential cmake ninja-build pkg-config git
  libtbb-dev libglm-dev libfmt-dev libcli11-dev nlohmann-json3-dev libtinyobjloader-dev libpng-dev
  libgtest-dev libgmock-dev libbenchmark-dev libembree-dev
  ocl-icd-opencl-dev opencl-headers pocl-opencl-icd clinfo
  gnuplot-nox clang-format
  clang-14 libclang-rt-14-dev
  libglfw3-dev libimgui-dev libgl-dev libgl1-mesa-dri xvfb xauth
  libopenmpi-dev openmpi-bin
  pybind11-dev python3-numpy python3-dev doxygen
)

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -eq 0 ]; then
  echo "install_deps: all ${#packages[@]} packages present"
  exit 0
fi
echo "install_deps: installing ${missing[*]}"
as_root=()
[ "$(id -u)" -eq 0 ] || as_root=(sudo)
export DEBIAN_FRONTEND=noninteractive
"${as_root[@]}" apt-get update -q
"${as_root[@]}" apt-get install -y -q --no-install-recommends "${missing[@]}"
