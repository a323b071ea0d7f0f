#!/usr/bin/env bash
# Manager + local agents against the in-process renderer, on the same scene and the same cores:
#   tools/bench/distributed_bench.sh [SCENE ...] [-- extra render args]
# Each run renders FRAMES frames of the scene (bricks, scene and agents kept between frames, as
# for an interactive session); the figure is the median over runs of the steady frames (all but
# the first, which pays for opening the volume and starting agents). Prints, per scene, both
# medians, the throughput ratio (in-process / distributed: 1 means distribution costs nothing)
# and the per-job overhead (extra wall time per brick). Figures, not a test: a quiet machine.
set -euo pipefail
here=$(cd "$(dirname "$0")/../.." && pwd)
bin=${BRICKCAST:-$here/build/brickcast}
runs=${RUNS:-3}
frames=${FRAMES:-4}
agents=${AGENTS:-local:2}
scenes=()
while [ $# -gt 0 ] && [ "$1" != "--" ]; do scenes+=("$1"); shift; done
[ "${1:-}" = "--" ] && shift
[ ${#scenes[@]} -gt 0 ] || scenes=("$here/scenes/ml256.json" "$here/scenes/colin27.json")
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT

median() { sort -g | awk '{a[NR]=$1} END {print a[int((NR+1)/2)]}'; }
# Median of the steady frames (all but the first) of one run.
wall() { /usr/bin/python3 -c 'import json,sys,statistics; f=json.load(open(sys.argv[1]))["frame_seconds"]; print(statistics.median(f[1:] or f))' "$1"; }
field() { /usr/bin/python3 -c 'import json,sys; print(json.load(open(sys.argv[1]))[sys.argv[2]])' "$1" "$2"; }

printf '%-14s %12s %12s %8s %14s\n' scene in-process distributed ratio "overhead/job"
for scene in "${scenes[@]}"; do
  : > "$tmp/local"; : > "$tmp/dist"
  for _ in $(seq "$runs"); do
    "$bin" render "$scene" --renderer cpu --frames "$frames" -o '' --stats "$tmp/l.json" "$@" > /dev/null
    wall "$tmp/l.json" >> "$tmp/local"
    "$bin" render "$scene" --agents "$agents" --frames "$frames" -o '' --stats "$tmp/d.json" "$@" > /dev/null 2>&1
    wall "$tmp/d.json" >> "$tmp/dist"
  done
  l=$(median < "$tmp/local"); d=$(median < "$tmp/dist"); jobs=$(field "$tmp/d.json" bricks_rendered)
  /usr/bin/python3 -c "import sys; l,d,j=map(float,sys.argv[1:4]); print('%-14s %10.3f s %10.3f s %8.2f %11.2f ms' % (sys.argv[4], l, d, l/d, 1e3*(d-l)/j))" "$l" "$d" "$jobs" "$(basename "$scene" .json)"
done
