#!/usr/bin/env bash
# The renderer benchmark of the README, in one run on the same cores: VTK's CPU ray caster and
# its GPU ray caster on Mesa's llvmpipe OpenGL under Xvfb (tools/bench/vtk_baseline.py, the
# peers a user would pick instead) and brickcast's cpu and vulkan brick renderers
# (build/tools/brickcast_render_bench), each the median of FRAMES frames after a warm-up, then
# the ratios to the faster VTK. Installs python3-vtk9 and xvfb for the peers if they are missing.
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
for mapper in fixed gpu; do
  /usr/bin/python3 "$here/tools/bench/vtk_baseline.py" "$scene" --mapper "$mapper" --frames "$frames" \
    --threads "$(nproc)" --json "$tmp/vtk_$mapper.json"
done
"$here/build/tools/brickcast_render_bench" "$scene" --frames "$frames" --json "$tmp/bc.json"
/usr/bin/python3 - "$tmp/vtk_fixed.json" "$tmp/vtk_gpu.json" "$tmp/bc.json" <<'PY'
import json, sys
peers = {**json.load(open(sys.argv[1])), **json.load(open(sys.argv[2]))}
ours = json.load(open(sys.argv[3]))
labels = {"vtk_fixed_point": "VTK FixedPoint ray caster", "vtk_gpu": "VTK GPU ray caster (llvmpipe)"}
for key, r in peers.items():
    print(f"{labels[key]:30s}: {r['median_ms']:7.1f} ms/frame")
best_key = min(peers, key=lambda k: peers[k]["median_ms"])
best = peers[best_key]["median_ms"]
print(f"faster VTK: {labels[best_key]}")
for name, r in ours.items():
    ratios = ", ".join(f"{labels[k].split(' ray')[0]} / brickcast = {p['median_ms'] / r['median_ms']:.2f}"
                       for k, p in peers.items())
    print(f"brickcast {name:7s}: {r['median_ms']:7.1f} ms/frame, {r['samples'] / (r['median_ms'] * 1e3):6.1f} M samples/s, "
          f"faster VTK / brickcast = {best / r['median_ms']:.2f} ({ratios})")
PY
