#!/usr/bin/env bash
# The viewer's latency against the steady frame of `render --agents`, same scene, same cores:
#   tools/bench/viewer_bench.sh [SCENE] [AGENTS]      (default scenes/ml256.json local:2)
# Runs the browser test's drag benchmark (tests/browser/viewer_test.mjs --bench: isolated view
# changes, then a 60-step drag at 30 Hz in Debian's chromium) RUNS times, and `render --agents
# AGENTS --frames 6` for the steady frame time (the median of frames 2..6). Prints the medians
# over runs and the ratio exact-after-a-change / steady frame. Figures, not a test.
# SERVE_ARGS: extra `brickcast serve` options (e.g. "--settle-ms 80").
set -euo pipefail
here=$(cd "$(dirname "$0")/../.." && pwd)
bin=${BRICKCAST:-$here/build/brickcast}
scene=${1:-$here/scenes/ml256.json}
agents=${2:-local:2}
runs=${RUNS:-3}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT

for i in $(seq "$runs"); do
  "$bin" render "$scene" --agents "$agents" --frames 6 -o "$tmp/r.png" --stats "$tmp/render-$i.json" > /dev/null 2>&1
  node "$here/tests/browser/viewer_test.mjs" --brickcast "$bin" --scene "$scene" --agents "$agents" \
    --bench "$tmp/viewer-$i.json" ${SERVE_ARGS:+--serve-args "$SERVE_ARGS"} > "$tmp/log-$i.txt" 2>&1 || { cat "$tmp/log-$i.txt"; exit 1; }
done
/usr/bin/python3 - "$tmp" "$runs" "$scene" "$agents" <<'PY'
import json, statistics, sys
tmp, runs, scene, agents = sys.argv[1], int(sys.argv[2]), sys.argv[3], sys.argv[4]
steady = statistics.median(statistics.median(json.load(open(f"{tmp}/render-{i}.json"))["frame_seconds"][1:]) * 1e3
                           for i in range(1, runs + 1))
s = [json.load(open(f"{tmp}/viewer-{i}.json"))["summary"] for i in range(1, runs + 1)]
m = lambda k: statistics.median(x[k] for x in s if x[k] is not None)
print(f"{scene} with --agents {agents}, medians of {runs} runs")
print(f"  steady frame of render --frames 6:          {steady:7.1f} ms")
print(f"  isolated change -> coarse image:            {m('isolated_coarse_ms_median'):7.1f} ms   (aim <= 100)")
print(f"  isolated change -> exact image:             {m('isolated_exact_ms_median'):7.1f} ms   "
      f"= {m('isolated_exact_ms_median') / steady:.2f} x steady (aim <= 1.5)")
print(f"  drag: pointer event -> coarse image:        {m('drag_coarse_latency_ms_median'):7.1f} ms   (p90 {m('drag_coarse_latency_ms_p90'):.1f})")
print(f"  drag: coarse frames per second:             {m('drag_coarse_fps'):7.1f}      (aim >= 10)")
print(f"  drag: coarse frame on the manager:          {m('drag_coarse_frame_ms_median'):7.1f} ms   (predicted {m('drag_coarse_predicted_ms_median'):.1f})")
print(f"  last drag change -> exact image:            {m('drag_last_change_to_exact_ms'):7.1f} ms")
PY
