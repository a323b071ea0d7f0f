#!/usr/bin/env bash
# The whole test suite from a fresh machine: install + build (tools/setup.sh), a one-node Slurm
# cluster for the Slurm agent tests (tools/slurm/local_cluster.sh), the README's main command
# as a smoke test, the CPU-only suites again under AddressSanitizer + UndefinedBehaviorSanitizer
# (SANITIZERS=0 skips them), then every GoogleTest through ctest. This is what CI runs (.ci/run).
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
build_dir=${BUILD_DIR:-$here/build}
bash "$here/tools/setup.sh"

bash "$here/tools/slurm/local_cluster.sh" start
trap 'bash "$here/tools/slurm/local_cluster.sh" stop' EXIT
export BRICKCAST_REQUIRE_SLURM=1

mkdir -p "$here/out"
"$build_dir/brickcast" render "$here/scenes/default.json" --agents local:2 -o "$here/out/default.png"

if [ "${SANITIZERS:-1}" != 0 ]; then
  asan_dir=${ASAN_BUILD_DIR:-$here/build-asan}
  cmake -S "$here" -B "$asan_dir" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DBRICKCAST_SANITIZE=ON
  cmake --build "$asan_dir" -j"${JOBS:-2}" --target brickcast_scheduler_tests brickcast_volume_tests brickcast_render_tests
  for suite in scheduler volume render; do
    echo "sanitizers: $suite"
    UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 "$asan_dir/tests/$suite/brickcast_${suite}_tests" --gtest_brief=1
  done
fi

ctest --test-dir "$build_dir" --output-on-failure -j"${JOBS:-2}" --timeout 900
