#!/usr/bin/python3
"""Plots of `brickcast simulate` traces (JSON lines; every run starts with a "start" line).

  plot_simulation.py --out PREFIX TRACE.jsonl [--timeline-policy P ...]

writes PREFIX-progress.png (fraction of bricks composited over time, one line per policy,
as the paper's Fig. 10) and PREFIX-timeline.png (per agent: busy, backup/rescue copy, idle,
interrupted by its owner, lost; one panel per policy chosen, by default the paper's
`dynamic` and the fastest policy).
Needs Debian's python3-matplotlib (hence /usr/bin/python3).
"""
import argparse
import json
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

COLOURS = {"busy": "#2b7bba", "backup": "#e8871e", "paused": "#c9c9c9", "lost": "#000000"}


def read_runs(path):
    runs = []
    with open(path) as f:
        for n, line in enumerate(f, 1):
            line = line.strip()
            if not line:
                continue
            try:
                e = json.loads(line)
            except json.JSONDecodeError as err:
                sys.exit(f"plot_simulation: {path}:{n}: not JSON: {err}")
            if e.get("event") == "start":
                runs.append([e])
            elif runs:
                runs[-1].append(e)
    if not runs:
        sys.exit(f"plot_simulation: {path}: no run (no \"start\" line)")
    return runs


def makespan(run):
    ends = [e["makespan"] for e in run if e.get("event") == "end"]
    return ends[-1] if ends else max(e.get("t", 0) for e in run)


def progress(runs, out):
    fig, ax = plt.subplots(figsize=(8, 5))
    for run in runs:
        start = run[0]
        g = start["grid"]
        total = start.get("bricks_total") or g[0] * g[1] * g[2]  # a striped frame counts every stripe's
        times = [e["t"] for e in run if e.get("event") in ("composite", "skip")]
        xs, ys = [0.0], [0.0]
        for i, t in enumerate(times, 1):
            xs += [t, t]
            ys += [ys[-1], i / total]
        ax.plot(xs, ys, label=f'{start["policy"]} ({makespan(run):.0f} s)', linewidth=1.5)
    ax.set_xlabel("time [s]")
    ax.set_ylabel("fraction of bricks composited")
    ax.set_ylim(0, 1.02)
    ax.set_xlim(left=0)
    ax.grid(alpha=0.3)
    ax.legend(loc="lower right", fontsize=8)
    ax.set_title(f'Rendering progress: {runs[0][0].get("scenario", "")}')
    fig.tight_layout()
    fig.savefig(out, dpi=120)
    plt.close(fig)


def agent_list(run):
    """The run's agents: those the start line names, then those that joined later (a real
    manager's agents connect during the frame and are named by their "agent" events)."""
    agents = {a["id"]: a for a in run[0]["agents"]}
    for e in run[1:]:
        a = e.get("agent")
        if isinstance(a, int) and a >= 0 and a not in agents:
            agents[a] = {"id": a, "name": e.get("name", f"agent-{a}")}
    return [agents[a] for a in sorted(agents)]


def intervals(run):
    """Per agent: (begin, end, kind) bars from the trace's agent states and sends."""
    agents = {a["id"]: a for a in agent_list(run)}
    state = {}
    since = {}
    copy = {}
    bars = {a: [] for a in agents}
    end = makespan(run)

    opened_kind = {}

    def close(a, t):
        s = state.get(a)
        if s in ("busy", "paused", "lost") and t > since[a]:
            kind = s
            # A real manager names the copy each busy span renders; the simulator's last send does.
            if s == "busy" and opened_kind.get(a, copy.get(a, "primary")) != "primary":
                kind = "backup"
            bars[a].append((since[a], t, kind))

    for e in run[1:]:
        ev = e.get("event")
        if ev == "send":
            copy[e["agent"]] = e.get("kind", "primary")
        elif ev == "agent":
            a, t = e["agent"], e["t"]
            if a in state:
                close(a, t)
            # A real manager writes "silent" for an agent it no longer hears: shown as paused.
            state[a], since[a] = ("paused" if e["state"] == "silent" else e["state"]), t
            if "kind" in e:
                opened_kind[a] = e["kind"]
            else:
                opened_kind.pop(a, None)
    for a in list(state):
        close(a, end)
    return bars, end


def timeline(runs, policies, out):
    chosen = [r for r in runs if r[0]["policy"] in policies] or runs[:1]
    n_agents = len(agent_list(chosen[0]))
    height = min(2.5 + 0.12 * n_agents, 7) * len(chosen)
    fig, axes = plt.subplots(len(chosen), 1, figsize=(10, height), squeeze=False)
    for ax, run in zip(axes[:, 0], chosen):
        bars, end = intervals(run)
        for a, spans in bars.items():
            for kind in COLOURS:
                xs = [(b, e - b) for b, e, k in spans if k == kind]
                if xs:
                    ax.broken_barh(xs, (a - 0.4, 0.8), facecolors=COLOURS[kind], linewidth=0)
        # Agents that never worked crowd out the rest: show up to the highest one that did.
        used = [a for a, spans in bars.items() if any(k in ("busy", "backup") for _, _, k in spans)]
        shown = max(used) + 1 if used else n_agents
        ax.set_xlim(0, end)
        ax.set_ylim(-0.6, shown - 0.4)
        ax.set_ylabel("agent")
        ax.set_title(f'{run[0]["policy"]}: makespan {end:.0f} s', fontsize=10)
        if shown <= 24:
            ax.set_yticks(range(shown))
            ax.set_yticklabels([a["name"] for a in agent_list(run)[:shown]], fontsize=7)
    axes[-1, 0].set_xlabel("time [s]  (white: idle)")
    handles = [plt.Rectangle((0, 0), 1, 1, color=c) for c in COLOURS.values()]
    labels = ["busy", "backup / rescue copy", "interrupted by owner", "lost"]
    fig.legend(handles, labels, loc="upper right", fontsize=8, ncol=4)
    fig.tight_layout(rect=(0, 0, 1, 0.97))
    fig.savefig(out, dpi=120)
    plt.close(fig)


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("trace")
    p.add_argument("--out", required=True, help="prefix of the PNG files")
    p.add_argument("--timeline-policy", action="append", help="policy whose timeline to draw (repeatable)")
    args = p.parse_args()
    runs = read_runs(args.trace)
    progress(runs, args.out + "-progress.png")
    best = min(runs, key=makespan)[0]["policy"]
    timeline(runs, args.timeline_policy or ["dynamic", best], args.out + "-timeline.png")


if __name__ == "__main__":
    main()
