#!/usr/bin/python3
"""scale_model.py [--out DIR] [--agents 1,2,...] [--policies dynamic,dynamic-eh,combined] [--runs K ...]

Issue #12's scale model: the simulator (brickcast simulate, the real scheduler) fed with costs
measured on this machine, for a 2048^3 volume in 32^3 bricks of 64 seen from a corner at 4096^2,
strong scaling from 1 to 1024 agents. Prints speed-up and efficiency per policy and agent count
and writes DIR/scale.json and DIR/scale.png (matplotlib).

Measured here (2026-12-21, this 2-core machine; the commands in the README's "Scale model"):
  * render: 4.1 ms per 64^3 brick for a one-thread CPU agent at a footprint of ~15k pixels
    (render scenes/ml256.json --renderer cpu --threads 1: render_seconds / bricks_rendered).
    At 4096^2 a brick of the 2048^3 volume has the same footprint as ml256's at 512^2 (the
    image grows as the brick count per axis), so the figure carries over.
  * per job: 1.6 ms of overhead (tools/bench/distributed_bench.sh, "overhead/job", ml256).
  * the manager, per tile (MEASURED below, 2026-12-22): its thread's CPU seconds per tile it
    received, checked and composited, and the tile's size, from
    `build/tools/brickcast_manager_load --agents 256 --image 4096 --run-length K` (one real
    manager, 32^3 bricks at 4096^2 seen from a corner: this scenario's grid and image), the mean
    of two runs; rgba32f.
  * tiles travel into the manager at 1.25 GB/s (10 GbE; loopback is faster, a cluster's link is
    what a real manager has).
--runs K: agents render runs of K bricks adjacent along the view's main axis (x here) and
composite them into one tile before sending (contract §5.2, `--run-length K`, implemented): a
job costs K bricks plus the agent's compositing of K tiles (AGENT_COMPOSITE_S a brick tile,
measured), one tile a run of the measured size, composited at the measured cost. Only run
lengths with measured figures are modelled.
"""
import argparse
import json
import os
import subprocess
import sys
import tempfile

HERE = os.path.dirname(os.path.abspath(__file__))
BIN = os.environ.get("BRICKCAST", os.path.join(HERE, "..", "..", "build", "brickcast"))

RENDER_S = 0.0041
OVERHEAD_S = 0.0016
BANDWIDTH = 1.25e9
# Run length -> (manager thread seconds per tile, tile bytes), brickcast_manager_load at 256
# agents, 4096^2, 32^3 bricks, manager thread CPU / tiles per second and MB/s / tiles per
# second (2026-12-22, after tiles were composited from their message: 0.096 / 0.100 ms and
# 177 / 177 KB for K = 1, 0.347 / 0.321 ms and 766 / 821 KB for K = 4).
MEASURED = {1: (0.000098, 177_000), 4: (0.000334, 794_000)}
# The agent's CPU compositor, per brick tile of a run (render_run, contract §5.2): 0.06 ms
# measured as the extra busy time per brick of runs of 4 against runs of 1 (ml256, tau 1, one
# agent, median of 3 A/B pairs), plus its alpha pass with tau < 1 (the in-process compositor's
# composite + read_alpha is 0.10 ms a tile of this footprint): 0.1 ms.
AGENT_COMPOSITE_S = 0.0001


def scenario(agents, policies, run):
    composite, tile = MEASURED[run]
    per_brick = 1 + (AGENT_COMPOSITE_S / RENDER_S if run > 1 else 0)
    runs_x = -(-32 // run)  # runs along x, the view's main axis from this corner
    return {
        "name": f"scale-{agents}-run{run}",
        "description": "2048^3 in 32^3 bricks of 64 at 4096^2, measured costs (tools/scale/scale_model.py)",
        "grid": [runs_x, 32, 32],
        "eye": [-1.5 * 32 / run, -1.3 * 32, -1.2 * 32],
        "brick_cost": float(run) * per_brick,
        "transfer": {"latency_s": OVERHEAD_S, "bandwidth_bytes_per_s": BANDWIDTH, "tile_bytes": tile},
        "composite_s": composite,
        "policies": policies,
        "agents": [{"name": "cpu", "count": agents, "seconds_per_cost": RENDER_S}],
    }


def simulate(sc, work):
    path = os.path.join(work, sc["name"] + ".json")
    out = os.path.join(work, sc["name"] + "-out.json")
    with open(path, "w") as f:
        json.dump(sc, f)
    subprocess.run([BIN, "simulate", path, "--json", out], check=True, stdout=subprocess.DEVNULL)
    with open(out) as f:
        return json.load(f)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--out", default="out/scale")
    ap.add_argument("--agents", default="1,2,4,8,16,32,64,128,256,512,1024")
    ap.add_argument("--policies", default="dynamic,dynamic-eh,combined")
    ap.add_argument("--runs", default="1,4", help="bricks composited per tile on the agent (1: none)")
    a = ap.parse_args()
    counts = [int(x) for x in a.agents.split(",")]
    policies = a.policies.split(",")
    runs = [int(x) for x in a.runs.split(",")]
    for k in runs:
        if k not in MEASURED:
            sys.exit(f"scale_model.py: --runs {k}: no measured cost for runs of {k} bricks (measured: "
                     f"{sorted(MEASURED)}); measure with brickcast_manager_load --run-length {k} and add it to MEASURED")
    os.makedirs(a.out, exist_ok=True)
    results = []
    with tempfile.TemporaryDirectory() as work:
        for run in runs:
            for n in counts:
                r = simulate(scenario(n, policies, run), work)
                for name, p in r["policies"].items():
                    results.append({"agents": n, "run": run, "policy": name, "makespan": p["makespan"],
                                    "lower_bound": p["lower_bound"]})
    one = {(x["policy"], x["run"]): x["makespan"] for x in results if x["agents"] == counts[0]}
    print(f"{'run':>4} {'policy':>12} " + " ".join(f"{n:>7}" for n in counts))
    for run in runs:
        for pol in policies:
            row = [x for x in results if x["run"] == run and x["policy"] == pol]
            base = one[(pol, 1)] if (pol, 1) in one else one[(pol, run)]
            for x in row:
                x["speedup"] = base * counts[0] / x["makespan"]
                x["efficiency"] = x["speedup"] / x["agents"]
            print(f"{run:>4} {pol:>12} " + " ".join(f"{x['efficiency']:7.2f}" for x in row))
    with open(os.path.join(a.out, "scale.json"), "w") as f:
        json.dump({"constants": {"render_s": RENDER_S, "overhead_s": OVERHEAD_S,
                                 "measured_composite_s_and_tile_bytes": MEASURED,
                                 "agent_composite_s": AGENT_COMPOSITE_S, "bandwidth_bytes_per_s": BANDWIDTH},
                   "results": results}, f, indent=1)
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(figsize=(7, 4.5))
    for run in runs:
        for pol in policies:
            row = [x for x in results if x["run"] == run and x["policy"] == pol]
            ax.plot([x["agents"] for x in row], [x["speedup"] for x in row], marker="o",
                    linestyle="-" if run == 1 else "--",
                    label=f"{pol}" + (", a tile a brick" if run == 1 else f", runs of {run} (--run-length {run})"))
    ax.plot(counts, counts, color="grey", linewidth=0.8, label="ideal")
    ax.set_xscale("log", base=2)
    ax.set_yscale("log", base=2)
    ax.set_xlabel("agents (one CPU thread each)")
    ax.set_ylabel("speed-up over one agent")
    ax.set_title("Scale model, measured costs: 2048³ in 32³ bricks at 4096², one manager")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(os.path.join(a.out, "scale.png"), dpi=110)
    print("wrote", os.path.join(a.out, "scale.json"), os.path.join(a.out, "scale.png"))


main()
