#!/usr/bin/env bash
# The suites that start `brickcast` processes (frame, distributed, serve) under AddressSanitizer +
# UndefinedBehaviorSanitizer: the test process (manager, viewer session) and every agent it starts
# are built with both. A tool, not part of CI: the ASan build of the whole binary costs some
# 6 minutes on two cores. Slurm, the Vulkan-agent pool and the peak-RSS tests are left out:
# no cluster, Mesa's own allocations, and ASan's shadow memory is not the release figure.
#   tools/sanitize_processes.sh            (builds build-asan with gcc; CI's CPU-only suites use build-fuzz)
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
asan_dir=${ASAN_BUILD_DIR:-$here/build-asan}
cmake -S "$here" -B "$asan_dir" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DBRICKCAST_SANITIZE=ON \
  "-DCMAKE_CXX_FLAGS_RELWITHDEBINFO=-O1 -g" "-DCMAKE_C_FLAGS_RELWITHDEBINFO=-O1 -g" > /dev/null
cmake --build "$asan_dir" -j"${JOBS:-2}" --target brickcast brickcast_frame_tests brickcast_distributed_tests \
  brickcast_serve_tests
export UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
rss_tests='LargeImage.An8192SquareRendersInStripesWithinTheBudgetAndEqualsTheWholeFrame:CompressedVolume.*'
status=0
for suite in frame distributed serve; do
  echo "sanitizers: $suite"
  "$asan_dir/tests/$suite/brickcast_${suite}_tests" --gtest_brief=1 \
    "--gtest_filter=-$rss_tests:*Slurm*:MixedPools.*" || status=1
done
exit $status
