#!/usr/bin/python3
"""The reference-code profile against the released 2015 AngioFE code's own LAC run.

  tools/reference_profile.py [--out DIR] [--cases NAME,...] [--seeds N,...] [-j N] [--no-run] [--angio-run PATH]

1. Runs the cases of configs/studies/reference_profile.yaml (default: all) through tools/study.py:
   -j runs at a time (default one), niced, completed runs reused, every run to day 3.78 (growth step 19, where
   the reference run stopped).
2. Reads each run's stats.csv at growth steps 5, 12 and 19 and the reference trajectory
   (docs/data/angiofe2015_lac_trajectory.csv: one run of the released code, seed 1393430475).
3. Prints a Markdown table per case: the seed band (mean, min–max, the 95 % prediction interval
   of ONE further realisation, t-based: the reference is one realisation) against the reference
   value, with inside/outside; writes it to DIR/reference_profile.md, and the figure
   docs/img/reference_profile.png (C_yy, C_zz, total length, branch points, anastomoses against
   the day: every seed of each case against the reference).
"""
import argparse
import csv
import math
import os
import subprocess
import sys

import yaml

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
STUDY = os.path.join(ROOT, "configs", "studies", "reference_profile.yaml")
REFERENCE = os.path.join(ROOT, "docs", "data", "angiofe2015_lac_trajectory.csv")
FIGURE = os.path.join(ROOT, "docs", "img", "reference_profile.png")
STEPS = (5, 12, 19)
# (label, our stats.csv column, the reference column)
QUANTITIES = (("C_yy", "eyy", "C_yy"), ("C_zz", "ezz", "C_zz"), ("total length (µm)", "length", "total_length_um"),
              ("branch points", "branch_points", "branch_points"), ("anastomoses", "anastomoses", "anastomoses"))
# Two-sided 97.5 % Student t quantiles by degrees of freedom.
T975 = {1: 12.706, 2: 4.303, 3: 3.182, 4: 2.776, 5: 2.571, 6: 2.447, 7: 2.365, 8: 2.306, 9: 2.262, 10: 2.228}


def reference_rows():
    with open(REFERENCE) as f:
        return {int(r["growth_step"]): r for r in csv.DictReader(f)}


def run_stats(run_dir):
    path = os.path.join(run_dir, "stats.csv")
    if not os.path.isfile(path):
        return None
    with open(path) as f:
        return {int(r["step"]): r for r in csv.DictReader(f)}


def band(values):
    n = len(values)
    mean = sum(values) / n
    sd = math.sqrt(sum((v - mean) ** 2 for v in values) / (n - 1)) if n > 1 else 0.0
    half = T975.get(n - 1, 1.96) * sd * math.sqrt(1 + 1 / n) if n > 1 else float("nan")
    return {"mean": mean, "min": min(values), "max": max(values), "lo": mean - half, "hi": mean + half, "n": n}


def fmt(v):
    if abs(v) >= 1000:
        return f"{v:,.0f}"
    if abs(v) >= 100:
        return f"{v:.0f}"
    return f"{v:.3g}" if abs(v) < 1 else f"{v:.1f}"


def load_case(out, case, seeds):
    runs = {}
    for seed in seeds:
        stats = run_stats(os.path.join(out, "runs", case, f"seed{seed}"))  # study.py's layout
        if stats and max(STEPS) in stats:
            runs[seed] = stats
    return runs


def table(case, runs, ref):
    lines = [f"**{case}** ({len(runs)} seeds: {', '.join(str(s) for s in sorted(runs))})", "",
             "| step (day) | quantity | reference | seed mean | min – max | 95 % prediction interval | reference inside? |",
             "|---|---|---|---|---|---|---|"]
    for step in STEPS:
        day = float(ref[step]["day"])
        for label, ours, theirs in QUANTITIES:
            values = [float(r[step][ours]) for r in runs.values()]
            if not any(values):  # growth alone: no contraction
                continue
            b = band(values)
            r = float(ref[step][theirs])
            inside = "yes" if b["lo"] <= r <= b["hi"] else ("above band" if r > b["hi"] else "below band")
            lines.append(f"| {step} ({day:.2f}) | {label} | {fmt(r)} | {fmt(b['mean'])} | {fmt(b['min'])} – {fmt(b['max'])} "
                         f"| {fmt(b['lo'])} – {fmt(b['hi'])} | {inside} |")
    return "\n".join(lines)


def figure(cases, ref):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, grid = plt.subplots(2, 3, figsize=(13, 7.5))
    axes = grid.flat
    steps = sorted(s for s in ref if s > 0)
    colours = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    for ax, (label, ours, theirs) in zip(axes, QUANTITIES):
        ax.plot([float(ref[s]["day"]) for s in steps], [float(ref[s][theirs]) for s in steps], "k-", lw=2.5,
                label="released 2015 code")
        for k, (case, runs) in enumerate(cases.items()):
            for i, stats in enumerate(runs.values()):
                rows = [stats[s] for s in sorted(stats) if s > 0]
                if not any(float(r[ours]) for r in rows):
                    continue
                ax.plot([float(r["time"]) for r in rows], [float(r[ours]) for r in rows], "-", lw=0.9,
                        color=colours[k % len(colours)], alpha=0.8, label=case if i == 0 else None)
        for s in STEPS:
            ax.axvline(float(ref[s]["day"]), color="0.8", lw=0.8, zorder=0)
        ax.set_xlabel("day")
        ax.set_title(label)
    handles, labels = [], []
    for ax in grid.flat[: len(QUANTITIES)]:
        for h, l in zip(*ax.get_legend_handles_labels()):
            if l not in labels:
                handles.append(h), labels.append(l)
    grid.flat[-1].axis("off")
    grid.flat[-1].legend(handles, labels, loc="center", fontsize=9,
                         title="LAC to day 3.78; thin lines: one seed each")
    fig.tight_layout()
    os.makedirs(os.path.dirname(FIGURE), exist_ok=True)
    fig.savefig(FIGURE, dpi=110)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--out", default=os.path.join(ROOT, "runs", "reference_profile"))
    ap.add_argument("--cases", help="comma-separated case names of the study file (default: all)")
    ap.add_argument("--seeds", help="comma-separated seeds to run (default: the study's)")
    ap.add_argument("-j", "--jobs", type=int, default=1, help="runs at a time (study.py -j)")
    ap.add_argument("--no-run", action="store_true", help="only tabulate the runs that exist")
    ap.add_argument("--angio-run", default=os.path.join(ROOT, "build", "bin", "angio-run"))
    args = ap.parse_args()
    with open(STUDY) as f:
        study = yaml.safe_load(f)
    names = [c["name"] for c in study["cases"]]
    chosen = args.cases.split(",") if args.cases else names
    unknown = [c for c in chosen if c not in names]
    if unknown:
        sys.exit(f"reference_profile: unknown case(s) {', '.join(unknown)}; the study has {', '.join(names)}")
    if not args.no_run:
        os.makedirs(args.out, exist_ok=True)
        subset = dict(study, cases=[c for c in study["cases"] if c["name"] in chosen])
        if args.seeds:
            subset["seeds"] = [int(x) for x in args.seeds.split(",")]
        subset["base"] = os.path.normpath(os.path.join(os.path.dirname(STUDY), study["base"]))
        if subset.get("reference") not in chosen:
            subset.pop("reference", None)
        path = os.path.join(args.out, "study.yaml")
        with open(path, "w") as f:
            yaml.safe_dump(subset, f, sort_keys=False, allow_unicode=True)
        command = ["nice", "-n", "10", sys.executable, os.path.join(ROOT, "tools", "study.py"), path,
                   "--out", args.out, "--angio-run", args.angio_run, "-j", str(args.jobs)]
        if subprocess.run(command).returncode != 0:
            print("reference_profile: some runs failed; tabulating the completed ones", file=sys.stderr)
    ref = reference_rows()
    cases = {c: load_case(args.out, c, study["seeds"]) for c in chosen}
    cases = {c: r for c, r in cases.items() if r}
    if not cases:
        sys.exit("reference_profile: no completed runs to tabulate")
    text = "\n\n".join(table(c, r, ref) for c, r in cases.items())
    print(text)
    with open(os.path.join(args.out, "reference_profile.md"), "w") as f:
        f.write(text + "\n")
    figure(cases, ref)
    print(f"\nfigure: {os.path.relpath(FIGURE, ROOT)}")


if __name__ == "__main__":
    main()
