#!/usr/bin/env bash
# The whole test suite from a fresh machine: install + build (tools/setup.sh), then every
# GoogleTest through ctest. This is what CI runs (.ci/run).
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
bash "$here/tools/setup.sh"
build_dir=${BUILD_DIR:-$here/build}
ctest --test-dir "$build_dir" --output-on-failure -j"${JOBS:-2}" --timeout 900
