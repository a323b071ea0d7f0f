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
  libhdf5-dev libzstd-dev libblosc-dev libgdcm-dev
  mricron-data python3 python3-numpy python3-matplotlib python3-zmq
  clang libclang-rt-14-dev clang-format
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

# Node.js and npm for the browser test: Debian's, unless the machine has its own already.
if ! command -v node > /dev/null || ! command -v npm > /dev/null; then
  echo "setup: installing nodejs npm"
  export DEBIAN_FRONTEND=noninteractive
  apt-get update -qq
  apt-get install -y -qq --no-install-recommends nodejs npm
fi
# playwright-core drives Debian's chromium (installed above); it downloads no browser.
browser_dir=$here/tests/browser
if [ ! -f "$browser_dir/node_modules/.package-lock.json" ] ||
   [ "$browser_dir/package-lock.json" -nt "$browser_dir/node_modules/.package-lock.json" ]; then
  (cd "$browser_dir" && PLAYWRIGHT_SKIP_BROWSER_DOWNLOAD=1 npm ci --no-audit --no-fund)
fi

build_dir=${BUILD_DIR:-$here/build}
cmake -S "$here" -B "$build_dir" -G Ninja -DCMAKE_BUILD_TYPE="${BUILD_TYPE:-Release}" ${CMAKE_ARGS:-}
cmake --build "$build_dir" -j"${JOBS:-2}"
