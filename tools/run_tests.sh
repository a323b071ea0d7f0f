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
rm -f "$here/out/default.png"
"$build_dir/brickcast" render "$here/scenes/default.json" --agents local:2 -o "$here/out/default.png"
/usr/bin/python3 "$here/tools/check_png.py" "$here/out/default.png" 512 512

# Every parser fuzzed for a bounded time under ASan + UBSan (tools/fuzz.sh builds build-fuzz): 6 s each keeps
# the whole run inside its 30 minutes on two cores (29.1 min with 10 s, 2026-12-22); long runs are tools/fuzz.sh.
FUZZ_SEED=${FUZZ_SEED:-1} bash "$here/tools/fuzz.sh" "${FUZZ_SECONDS:-6}" protocol survey_result scene range_cache \
  volume_header page_message zarr_metadata

if [ "${SANITIZERS:-1}" != 0 ]; then
  # Built in the fuzzers' folder (clang, ASan + UBSan, -O1): the libraries they share are compiled
  # once for both, and clang compiles them about twice as fast as gcc does with the sanitizers
  # (the separate gcc ASan folder cost 9.4 of CI's 30 minutes, 2026-12-22).
  # Not here: the frame, distributed and serve suites start `brickcast` processes, so they need
  # the whole binary built under ASan, some 6 more minutes of CI's 30 on two cores; they run
  # under ASan + UBSan in tools/sanitize_processes.sh, a tool run by hand (figures in the README).
  # Their parsers and message checks are covered here by the protocol and scene suites and by
  # the fuzzers above.
  asan_dir=${FUZZ_BUILD_DIR:-$here/build-fuzz}
  cmake --build "$asan_dir" -j"${JOBS:-2}" --target brickcast_io_tests brickcast_scheduler_tests brickcast_volume_tests \
    brickcast_scene_tests brickcast_protocol_tests brickcast_render_tests
  for suite in io scheduler volume scene protocol render; do
    echo "sanitizers: $suite"
    UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 "$asan_dir/tests/$suite/brickcast_${suite}_tests" --gtest_brief=1
  done
fi

ctest --test-dir "$build_dir" --output-on-failure --no-tests=error -j"${JOBS:-2}" --timeout 900

# A short soak: a manager and 4 agents through kills, pauses and junk (tools/soak.sh runs 200 frames).
# Fuzzing and soak are bounded short here (the whole run must stay under 30 minutes); long runs are tools.
bash "$here/tools/soak.sh" "${SOAK_FRAMES:-12}" 180
