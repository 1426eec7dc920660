#!/usr/bin/python3
"""Plots of one angio-run run directory: contraction vs time (from stats.csv) and the final
vessel alignment histogram (from summary.json), next to the random-3D-network reference
(fraction cos θ1 − cos θ2 in bin [θ1, θ2], model.md §7).

  tools/plot_run.py RUN_DIR [-o OUT.png]      (default RUN_DIR/plots/run.png)

Needs python3-matplotlib (Debian). Exits 1 with a reason when the run directory is incomplete."""
import argparse
import csv
import json
import math
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def read_stats(path):
    with open(path, newline="") as f:
        rows = list(csv.DictReader(f))
    if not rows:
        raise ValueError(f"{path}: no rows")
    return {k: [float(r[k]) for r in rows] for k in ("time", "exx", "eyy", "ezz", "tips", "segments")}


def random_network_histogram(bin_width):
    edges = [min(90.0, i * bin_width) for i in range(int(math.ceil(90.0 / bin_width)) + 1)]
    return [math.cos(math.radians(a)) - math.cos(math.radians(b)) for a, b in zip(edges, edges[1:])]


def plot(run_dir, out):
    stats = read_stats(os.path.join(run_dir, "stats.csv"))
    with open(os.path.join(run_dir, "summary.json")) as f:
        summary = json.load(f)
    fig, (left, right) = plt.subplots(1, 2, figsize=(11, 4.2))
    for key, label in (("exx", r"$\varepsilon_{xx}$"), ("eyy", r"$\varepsilon_{yy}$"), ("ezz", r"$\varepsilon_{zz}$")):
        left.plot(stats["time"], stats[key], marker="o", markersize=3, label=label)
    left.set_xlabel("time (days)")
    left.set_ylabel("contraction (−engineering strain)")
    left.set_title(f"contraction — {summary.get('status', '?')}, seed {summary.get('seed', '?')}")
    left.grid(alpha=0.3)
    left.legend()

    hist = summary.get("alignment_histogram", {})
    fractions = hist.get("fractions", [])
    width = hist.get("bin_width_deg", 0) or (90.0 / len(fractions) if fractions else 10.0)
    if fractions:
        centres = [width * (i + 0.5) for i in range(len(fractions))]
        right.bar(centres, fractions, width=0.9 * width, label="simulated (fraction of length)")
        ref = random_network_histogram(width)[: len(fractions)]
        right.plot(centres, ref, "k--", marker=".", label="random 3-D network")
        right.legend(loc="upper left", fontsize="small")
    else:
        right.text(0.5, 0.5, "no alignment histogram in summary.json", ha="center", transform=right.transAxes)
    right.set_xlabel("angle to the x axis (degrees)")
    right.set_ylabel("fraction")
    right.set_xlim(0, 90)
    right.set_title("vessel alignment at the last step")
    right.grid(alpha=0.3)
    fig.tight_layout()
    os.makedirs(os.path.dirname(os.path.abspath(out)), exist_ok=True)
    fig.savefig(out, dpi=120)
    return out


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("run_dir")
    parser.add_argument("-o", "--output")
    args = parser.parse_args()
    out = args.output or os.path.join(args.run_dir, "plots", "run.png")
    try:
        print(plot(args.run_dir, out))
    except (OSError, ValueError, KeyError, json.JSONDecodeError) as e:
        print(f"plot_run: {e}", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
