#!/usr/bin/env bash
# The renderer benchmark of the README, in one run on the same cores: VTK's CPU ray caster
# (tools/bench/vtk_baseline.py, the baseline) and brickcast's cpu and vulkan brick renderers
# (build/tools/brickcast_render_bench), each the median of FRAMES frames after a warm-up, then
# the ratios. Installs python3-vtk9 and xvfb for the baseline if they are missing.
#   tools/bench/renderers.sh [SCENE]      (default scenes/ml256.json)
set -euo pipefail
here=$(cd "$(dirname "$0")/../.." && pwd)
scene=${1:-$here/scenes/ml256.json}
frames=${FRAMES:-5}
missing=()
for p in python3-vtk9 xvfb; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
/usr/bin/python3 "$here/tools/bench/vtk_baseline.py" "$scene" --frames "$frames" --threads "$(nproc)" --json "$tmp/vtk.json"
"$here/build/tools/brickcast_render_bench" "$scene" --frames "$frames" --json "$tmp/bc.json"
/usr/bin/python3 - "$tmp/vtk.json" "$tmp/bc.json" <<'PY'
import json, sys
vtk = json.load(open(sys.argv[1]))["vtk_fixed_point"]["median_ms"]
ours = json.load(open(sys.argv[2]))
print(f"VTK FixedPoint ray caster: {vtk:.1f} ms/frame (baseline)")
for name, r in ours.items():
    print(f"brickcast {name:7s}: {r['median_ms']:7.1f} ms/frame, {r['samples'] / (r['median_ms'] * 1e3):6.1f} M samples/s, "
          f"VTK / brickcast = {vtk / r['median_ms']:.2f}")
PY
