#!/usr/bin/python3
"""Pareto plot of a `brickcast study` run: time against PSNR, one mark per setting, the
front (no setting both faster and at least as accurate) joined and highlighted.

  plot_study.py STUDY.json OUT.png [TITLE]

Needs Debian's python3-matplotlib (hence /usr/bin/python3)."""
import json
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt

MARKS = {"baseline": "*", "step": "o", "tau": "s", "tile_format": "^", "interpolation": "D", "brick_size": "v",
         "renderer": "P", "preintegration": "X", "preintegration_table": "x", "jitter": "1", "grid": "."}


def main():
    points = json.load(open(sys.argv[1]))
    title = sys.argv[3] if len(sys.argv) > 3 else ""
    cap = max([p["psnr"] for p in points if p["psnr"] is not None] or [100]) + 5
    fig, ax = plt.subplots(figsize=(9, 5.5))
    # Axes without a mark of their own still get drawn, so no setting silently drops out.
    axes = list(MARKS) + sorted({p["axis"] for p in points} - set(MARKS))
    for axis in axes:
        mark = MARKS.get(axis, "h")
        pts = [p for p in points if p["axis"] == axis]
        if pts:
            ax.scatter([p["median_ms"] for p in pts], [p["psnr"] if p["psnr"] is not None else cap for p in pts],
                       marker=mark, label=axis, alpha=0.7)
    front = sorted((p for p in points if p["pareto"]), key=lambda p: p["median_ms"])
    ax.plot([p["median_ms"] for p in front], [p["psnr"] if p["psnr"] is not None else cap for p in front], "k-", lw=1.5,
            label="Pareto front")
    for p in front:
        ax.annotate(p["label"], (p["median_ms"], p["psnr"] if p["psnr"] is not None else cap), fontsize=7,
                    xytext=(4, 3), textcoords="offset points")
    ax.set_xscale("log")
    ax.set_xlabel("median time per frame [ms] (log)")
    ax.set_ylabel("PSNR against the step-1/8 reference [dB]")
    ax.set_title(f"Speed against accuracy: {title}")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(sys.argv[2], dpi=120)


if __name__ == "__main__":
    main()
