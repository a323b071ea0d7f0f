#!/usr/bin/env bash
# Installs every Debian package brickcast's build, tests and default scene use, then configures
# and builds it. Idempotent: packages already present are kept, an existing build is reused.
#   tools/setup.sh            install + build (Release, build/)
#   BUILD_TYPE=Debug tools/setup.sh
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)

packages=(
  build-essential cmake ninja-build pkg-config git
  libvulkan-dev mesa-vulkan-drivers vulkan-tools glslang-tools spirv-tools
  libglm-dev libzmq3-dev cppzmq-dev libsodium-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  nlohmann-json3-dev libcli11-dev libspdlog-dev libfmt-dev libtbb-dev
  libinsighttoolkit5-dev zlib1g-dev libspng-dev libtinyexr-dev
  mricron-data python3 python3-numpy python3-matplotlib python3-zmq
  clang libclang-rt-14-dev
  libboost-dev chromium
)

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  echo "setup: installing ${missing[*]}"
  export DEBIAN_FRONTEND=noninteractive
  apt-get update -qq
  apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi

build_dir=${BUILD_DIR:-$here/build}
cmake -S "$here" -B "$build_dir" -G Ninja -DCMAKE_BUILD_TYPE="${BUILD_TYPE:-Release}" ${CMAKE_ARGS:-}
cmake --build "$build_dir" -j"${JOBS:-2}"
