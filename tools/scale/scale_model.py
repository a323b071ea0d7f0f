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
  * compositing: 0.11 ms per tile on the manager's CPU compositor (composite_seconds / tiles).
  * tile: 15k pixels of rgba32f = 245 KB; into the manager at 1.25 GB/s (10 GbE; loopback is
    faster, a cluster's link is what a real manager has).
--runs K models agents that composite K bricks adjacent along the view's main axis into one tile
before sending (fewer, larger messages): cost K per job, one tile per run whose footprint is
1 + 0.35 (K - 1) times a brick's (the union of K stacked footprints seen from a corner).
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
COMPOSITE_S = 0.00011
TILE_BYTES = 245_000
BANDWIDTH = 1.25e9


def scenario(agents, policies, run):
    tile = TILE_BYTES * (1 + 0.35 * (run - 1))
    return {
        "name": f"scale-{agents}-run{run}",
        "description": "2048^3 in 32^3 bricks of 64 at 4096^2, measured costs (tools/scale/scale_model.py)",
        "grid": [32, 32, 32 // run],
        "eye": [-1.5 * 32, -1.3 * 32, -1.2 * 32 // run],
        "brick_cost": float(run),
        "transfer": {"latency_s": OVERHEAD_S, "bandwidth_bytes_per_s": BANDWIDTH, "tile_bytes": tile},
        "composite_s": COMPOSITE_S * (1 + 0.35 * (run - 1)),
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
        json.dump({"constants": {"render_s": RENDER_S, "overhead_s": OVERHEAD_S, "composite_s": COMPOSITE_S,
                                 "tile_bytes": TILE_BYTES, "bandwidth_bytes_per_s": BANDWIDTH},
                   "results": results}, f, indent=1)
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(figsize=(7, 4.5))
    for run in runs:
        for pol in policies:
            row = [x for x in results if x["run"] == run and x["policy"] == pol]
            ax.plot([x["agents"] for x in row], [x["speedup"] for x in row], marker="o",
                    linestyle="-" if run == 1 else "--", label=f"{pol}" + ("" if run == 1 else f", runs of {run} on the agent"))
    ax.plot(counts, counts, color="grey", linewidth=0.8, label="ideal")
    ax.set_xscale("log", base=2)
    ax.set_yscale("log", base=2)
    ax.set_xlabel("agents (one CPU thread each)")
    ax.set_ylabel("speed-up over one agent")
    ax.set_title("Scale model: 2048³ in 32³ bricks at 4096², one manager")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(os.path.join(a.out, "scale.png"), dpi=110)
    print("wrote", os.path.join(a.out, "scale.json"), os.path.join(a.out, "scale.png"))


main()
