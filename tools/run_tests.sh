#!/usr/bin/env bash
# The whole test suite from a fresh machine: install + build (tools/setup.sh), a one-node Slurm
# cluster for the Slurm agent tests (tools/slurm/local_cluster.sh), the README's main command
# as a smoke test, then every GoogleTest through ctest. This is what CI runs (.ci/run).
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
build_dir=${BUILD_DIR:-$here/build}
bash "$here/tools/setup.sh"

bash "$here/tools/slurm/local_cluster.sh" start
trap 'bash "$here/tools/slurm/local_cluster.sh" stop' EXIT
export BRICKCAST_REQUIRE_SLURM=1

mkdir -p "$here/out"
"$build_dir/brickcast" render "$here/scenes/default.json" --agents local:2 -o "$here/out/default.png"

ctest --test-dir "$build_dir" --output-on-failure -j"${JOBS:-2}" --timeout 900
