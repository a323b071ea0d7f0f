#!/usr/bin/env bash
# The soak run of issue #10: tools/soak.sh [FRAMES [SECONDS]] (default 200 frames, at most 900 s):
# one manager, 4 local agents, ml256 at 128^2, random agent kills and restarts, SIGSTOP/SIGCONT
# and a misbehaving peer between and during frames. Exits non-zero when any frame differs from
# the clean image, the manager's RSS or file descriptors grow, or a cache temporary is left.
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
build_dir=${BUILD_DIR:-$here/build}
exec "$build_dir/tools/brickcast_soak" "$here/scenes/ml256.json" --frames "${1:-200}" --seconds "${2:-900}"
