#!/usr/bin/python3
"""Plots of angio-run run directories, one or several overlaid (seeds, or UNC / LAC / SAC):
the dimensionless probes (a box's contraction), tips and stress sprouts, mean φ, Newton iterations and wall seconds per step against
time (stats.csv), and the last step's vessel alignment next to the random-3D-network reference
(fraction cos θ1 − cos θ2 in bin [θ1, θ2], model.md §7; from summary.json).

  tools/plot_run.py RUN_DIR [RUN_DIR ...] [-o OUT.png] [--band] [--labels A,B,...]

A running or killed run (RUN.partial, or no summary.json yet) is plotted up to its last whole
line of stats.csv and marked as such. --band draws the runs as their mean and min–max envelope
per step (runs of the same scene with different seeds) instead of one line each. Default output:
RUN_DIR/plots/run.png of the first run. Needs python3-matplotlib (Debian). Exits 1 with a reason
when a run directory has no stats.csv.
"""
import argparse
import csv
import json
import math
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

PANELS = [("probes", None, "dimensionless probes (contraction > 0: shrinking)"),  # None: the run's own
          ("network", ["tips", "stress_sprouts"], "count"),
          ("phi", ["phi"], "mean vessel volume fraction φ"),
          ("newton", ["newton_iterations"], "Newton iterations per step"),
          ("cost", ["wall_s"], "wall seconds per step")]


def resolve(path):
    if not os.path.isdir(path) and os.path.isdir(path + ".partial"):
        return path + ".partial"
    return path


def read_run(path):
    path = resolve(path)
    stats_path = os.path.join(path, "stats.csv")
    if not os.path.exists(stats_path):
        raise ValueError(f"{path}: no stats.csv (not a run directory, or the run has not started a step)")
    with open(stats_path, newline="") as f:
        rows = list(csv.reader(f))
    header = rows[0] if rows else []
    body = [r for r in rows[1:] if len(r) == len(header)]  # a running run's last line may be partial
    if not body:
        raise ValueError(f"{stats_path}: no whole rows")
    stats = {k: [float(r[i]) for r in body] for i, k in enumerate(header)}
    summary = None
    summary_path = os.path.join(path, "summary.json")
    if os.path.exists(summary_path) and os.path.getsize(summary_path) > 0:
        with open(summary_path) as f:
            summary = json.load(f)
    status = summary.get("status", "?") if summary else ("running or killed" if path.endswith(".partial") else "no summary")
    return {"path": path, "stats": stats, "summary": summary, "status": status, "probes": strain_probes(path, header)}


def strain_probes(path, header):
    """The run's dimensionless probe columns (strain, contraction: a box's eyy, ezz, exx), from
    stats.csv's CSVW sidecar; without one, the box's."""
    meta_path = os.path.join(path, "stats.csv-metadata.json")
    if not os.path.exists(meta_path):
        return [k for k in ("eyy", "ezz", "exx") if k in header]
    with open(meta_path) as f:
        columns = json.load(f)["tableSchema"]["columns"]
    return [c["name"] for c in columns if c.get("dc:description", "").startswith("probe:") and c.get("unit") == "1"]


def random_network_histogram(bin_width):
    edges = [min(90.0, i * bin_width) for i in range(int(math.ceil(90.0 / bin_width)) + 1)]
    return [math.cos(math.radians(a)) - math.cos(math.radians(b)) for a, b in zip(edges, edges[1:])]


def draw_band(ax, runs, key, label):
    n = min(len(r["stats"]["time"]) for r in runs)
    t = runs[0]["stats"]["time"][:n]
    values = [[r["stats"][key][i] for r in runs] for i in range(n)]
    mean = [sum(v) / len(v) for v in values]
    ax.fill_between(t, [min(v) for v in values], [max(v) for v in values], alpha=0.25)
    ax.plot(t, mean, label=f"{label} (mean of {len(runs)}, min–max)")


def plot(runs, labels, out, band):
    fig, axes = plt.subplots(2, 3, figsize=(15, 8))
    axes = axes.ravel()
    for ax, (name, keys, ylabel) in zip(axes, PANELS):
        for key in keys or list(dict.fromkeys(k for r in runs for k in r["probes"])):
            if not all(key in r["stats"] for r in runs):
                continue
            if band and len(runs) > 1:
                draw_band(ax, runs, key, key)
                continue
            for run, label in zip(runs, labels):
                tag = key if len(runs) == 1 else f"{label}: {key}"
                ax.plot(run["stats"]["time"], run["stats"][key], marker="o", markersize=2, label=tag)
        ax.set_xlabel("time (days)")
        ax.set_ylabel(ylabel)
        ax.grid(alpha=0.3)
        if ax.lines:
            ax.legend(fontsize="x-small")
    hist_ax = axes[len(PANELS)]
    width = 10.0
    for run, label in zip(runs, labels):
        hist = (run["summary"] or {}).get("alignment_histogram", {})
        fractions = hist.get("fractions", [])
        if not fractions:
            continue
        width = hist.get("bin_width_deg", 0) or 90.0 / len(fractions)
        centres = [width * (i + 0.5) for i in range(len(fractions))]
        hist_ax.plot(centres, fractions, marker="o", label=label)
    ref = random_network_histogram(width)
    hist_ax.plot([width * (i + 0.5) for i in range(len(ref))], ref, "k--", label="random 3-D network")
    hist_ax.set_xlim(0, 90)
    hist_ax.set_xlabel("angle to the x axis (degrees)")
    hist_ax.set_ylabel("fraction of vessel length")
    hist_ax.set_title("alignment at the last step (completed runs)", fontsize=9)
    hist_ax.grid(alpha=0.3)
    hist_ax.legend(fontsize="x-small")
    title = "; ".join(f"{label}: {run['status']}" +
                      (f", seed {run['summary'].get('seed')}" if run["summary"] else "") for run, label in zip(runs, labels))
    fig.suptitle(title if len(title) < 160 else f"{len(runs)} runs", fontsize=10)
    fig.tight_layout(rect=(0, 0, 1, 0.96))
    os.makedirs(os.path.dirname(os.path.abspath(out)), exist_ok=True)
    fig.savefig(out, dpi=110)
    plt.close(fig)
    return out


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("run_dirs", nargs="+")
    parser.add_argument("-o", "--output")
    parser.add_argument("--band", action="store_true", help="mean and min–max envelope of the runs")
    parser.add_argument("--labels", help="comma-separated names of the runs (default: their folder names)")
    args = parser.parse_args()
    try:
        runs = [read_run(p) for p in args.run_dirs]
        labels = args.labels.split(",") if args.labels else [os.path.basename(os.path.normpath(p)) for p in args.run_dirs]
        if len(labels) != len(runs):
            raise ValueError(f"{len(labels)} labels for {len(runs)} runs")
        out = args.output or os.path.join(runs[0]["path"], "plots", "run.png")
        print(plot(runs, labels, out, args.band))
    except (OSError, ValueError, KeyError, json.JSONDecodeError) as e:
        print(f"plot_run: {e}", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
