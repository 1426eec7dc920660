#!/usr/bin/python3
"""One picture per stability map from the table of build/bin/stability_map.

  tools/stability_map_plot.py stability_map.csv --out docs/img

Each map is a grid of cells, one panel per series (time scheme, Newton variant, mesh), coloured
by outcome: converged, converged after cut-back, failed with an error, WRONG (a converged answer
that is not right; must not occur). Each converged cell is labelled with its ε_yy, each failed one
with the error code. Writes DIR/stability_MAP.png and prints a Markdown table per map.
"""
import argparse
import csv
import math
import os
import sys
from collections import OrderedDict

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from matplotlib.colors import ListedColormap  # noqa: E402

OUTCOMES = ["converged", "cut-back", "failed", "WRONG"]
COLOURS = ["#4caf50", "#cddc39", "#ff9800", "#d50000"]


def short_error(detail):
    for code in ("ELEMENT_INVERTED", "SOLVE_FAILED", "INVALID_ARGUMENT", "INTERNAL"):
        if code in detail:
            return {"ELEMENT_INVERTED": "J≤0", "SOLVE_FAILED": "no conv.", "INVALID_ARGUMENT": "invalid",
                    "INTERNAL": "internal"}[code]
    return "error"


def label(row):
    if row["outcome"] in ("converged", "cut-back"):
        return f"{float(row['eyy']):.3g}" + (f"\n({row['cutbacks']} cb)" if row["outcome"] == "cut-back" else "")
    return short_error(row["detail"]) if row["outcome"] == "failed" else "WRONG"


def tick(value, name, variants=()):
    v = float(value)
    if name == "variant":
        return variants[int(v)]
    if name == "tau_over_dt":
        return f"1e{int(round(math.log10(v)))}" if v > 0 else "0"
    return f"{v:g}"


def plot_map(name, rows, out_dir):
    series = list(OrderedDict.fromkeys(r["series"] for r in rows))
    variants = ()
    if all(len({r["y"] for r in rows if r["series"] == s}) == 1 for s in series) and len(series) > 1:
        # One row per series (the Newton variants): a single panel reads better.
        rows = [dict(r, series=name, y_name="variant", y=str(series.index(r["series"]))) for r in rows]
        variants = [s.replace(", ", "\n") for s in series]
        series = [name]
    fig, axes = plt.subplots(1, len(series), figsize=(max(4.2 * len(series), 6.5) + 1, 4.2), squeeze=False)
    cmap = ListedColormap(COLOURS)
    for ax, s in zip(axes[0], series):
        cells = [r for r in rows if r["series"] == s]
        xs = sorted({float(r["x"]) for r in cells})
        ys = sorted({float(r["y"]) for r in cells})
        grid = [[math.nan] * len(xs) for _ in ys]
        for r in cells:
            i, j = ys.index(float(r["y"])), xs.index(float(r["x"]))
            grid[i][j] = OUTCOMES.index(r["outcome"])
            ax.text(j, i, label(r), ha="center", va="center", fontsize=7)
        ax.imshow(grid, cmap=cmap, vmin=-0.5, vmax=3.5, origin="lower", aspect="auto")
        ax.set_xticks(range(len(xs)), [tick(x, cells[0]["x_name"]) for x in xs], fontsize=8)
        ax.set_yticks(range(len(ys)), [tick(y, cells[0]["y_name"], variants) for y in ys], fontsize=7)
        ax.set_xlabel(cells[0]["x_name"].replace("_", " ") + (" (× the history's a)" if cells[0]["x_name"] == "load" else ""))
        ax.set_ylabel(cells[0]["y_name"].replace("_", " ").replace("tau over dt", "τ/Δt"))
        ax.set_title(s, fontsize=10)
    handles = [plt.Rectangle((0, 0), 1, 1, color=c) for c in COLOURS]
    fig.legend(handles, OUTCOMES, loc="lower center", ncol=4, fontsize=8)
    fig.suptitle(f"stability map: {name} (cell text: ε_yy after the history's 3 steps, or the error)", fontsize=11)
    fig.tight_layout(rect=(0, 0.07, 1, 0.95))
    path = os.path.join(out_dir, f"stability_{name}.png")
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def markdown(name, rows):
    lines = [f"**{name}**", "", "| series | " + rows[0]["x_name"] + " | " + rows[0]["y_name"] +
             " | outcome | ε_yy | Newton its | cut-backs | min J | detail |", "|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        eyy = f"{float(r['eyy']):.6g}" if r["outcome"] in ("converged", "cut-back") else "—"
        detail = r["detail"].replace("|", "/")[:140]
        lines.append(f"| {r['series']} | {float(r['x']):g} | {r['series'] if r['y_name'] == 'variant' else tick(r['y'], r['y_name'])} | "
                     f"{r['outcome']} | {eyy} | {r['newton_iterations']} | {r['cutbacks']} | "
                     f"{float(r['min_jacobian']):.3g} | {detail} |")
    return "\n".join(lines)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("table")
    ap.add_argument("--out", default="docs/img")
    a = ap.parse_args()
    with open(a.table, newline="") as f:
        rows = list(csv.DictReader(f))
    if not rows:
        sys.exit(f"{a.table}: no cells")
    os.makedirs(a.out, exist_ok=True)
    wrong = [r for r in rows if r["outcome"] == "WRONG"]
    for name in OrderedDict.fromkeys(r["map"] for r in rows):
        cells = [r for r in rows if r["map"] == name]
        print(plot_map(name, cells, a.out), file=sys.stderr)
        print(markdown(name, cells) + "\n")
    print(f"{len(rows)} cells, {len(wrong)} WRONG", file=sys.stderr)
    return 1 if wrong else 0


if __name__ == "__main__":
    sys.exit(main())
