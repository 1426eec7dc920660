#!/usr/bin/python3
"""Is a symmetric scene's result symmetric? Paired probes of a study's runs, compared over the seeds.

A scene whose gel, mesh and constraints are the same under a reflection (the quarter disc under
x <-> y, the anchored strip under x -> -x) must give mirror probes that agree up to seed noise:
one realisation (its random fibrils and fragments) is never symmetric, but the mean over seeds
of the difference must vanish. Each --pair A=B (or A=-B: the mirror flips the sign) names two
stats.csv columns; per seed, d = A - (±B) at the last step, and over the seeds:

  independent  mean d, its 95 % interval and t = mean / SE, next to the probes' own means. Pass:
               no detectable asymmetry, |t| below the two-sided Student-t quantile of a 1 %
               family-wise level over the pairs (Bonferroni).
  against      with --against STUDY2, B is read from another study's runs of the same seeds (its
               only case, or STUDY2/runs/CASE): e.g. the same gel turned in space, whose
               realisations differ from these; the seeds are then independent pairs.
  mirror pair  with --mirror-case CASE (runs of growth.mirror_realisation_xy: the same seed's
               realisation reflected across x = y), d = A(seed) - (±B)(seed, mirrored): the
               path-by-path comparison, where the realisation's own lean cancels and what is
               left is what the rules and the solve do differently under the reflection, plus
               the divergence rounding starts. Same pass rule.

  tools/scene_symmetry.py STUDY --pair A=B [--pair ...] [--case CASE] [--mirror-case CASE] [--against STUDY2]
                          [--markdown FILE] [--png FILE]
STUDY is a tools/study.py folder (runs/CASE/seedN/stats.csv); --case defaults to its only case
not named by --mirror-case. --png draws each pair's probe curves over time (mean and 95 % band
over the seeds). Exit status: 0 every comparison passes; 1 one does not; 2 missing runs or columns."""
import argparse
import csv
import glob
import math
import os
import re
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from angio_study.analysis import student_t_quantile  # noqa: E402  (the studies' one t table)

FAMILY_ALPHA = 0.01


class Missing(Exception):
    pass


def parse_pair(text):
    m = re.fullmatch(r"(\w+)=(-?)(\w+)", text)
    if not m:
        raise argparse.ArgumentTypeError(f"'{text}': a pair is COLUMN=COLUMN or COLUMN=-COLUMN")
    return m.group(1), (-1.0 if m.group(2) else 1.0), m.group(3)


def read_stats(run):
    path = os.path.join(run, "stats.csv")
    with open(path) as f:
        rows = list(csv.DictReader(f))
    if not rows:
        raise Missing(f"{path}: no rows")
    return rows


def case_runs(study, case):
    runs = {}
    for run in glob.glob(os.path.join(study, "runs", case, "seed*")):
        m = re.search(r"seed(\d+)$", run)
        if m and os.path.exists(os.path.join(run, "summary.json")):
            runs[int(m.group(1))] = run
    if not runs:
        raise Missing(f"{study}/runs/{case}: no finished runs")
    return runs


def only_case_runs(study):
    """STUDY/runs/CASE, or the only case of STUDY."""
    study = os.path.normpath(study)
    if os.path.basename(os.path.dirname(study)) == "runs":
        return case_runs(os.path.dirname(os.path.dirname(study)), os.path.basename(study))
    cases = sorted(os.path.basename(c) for c in glob.glob(os.path.join(study, "runs", "*")) if os.path.isdir(c))
    if len(cases) != 1:
        raise Missing(f"{study}: --against needs one case (cases: {', '.join(cases) or 'none'}); give STUDY/runs/CASE")
    return case_runs(study, cases[0])


def column(rows, name, run):
    if name not in rows[0]:
        raise Missing(f"{run}/stats.csv: no column '{name}' (its probes: {', '.join(rows[0])})")
    return [float(r[name]) for r in rows]


def summary(values):
    n = len(values)
    mean = sum(values) / n
    sd = math.sqrt(sum((v - mean) ** 2 for v in values) / (n - 1)) if n > 1 else float("nan")
    se = sd / math.sqrt(n)
    half = student_t_quantile(0.975, n - 1) * se if n > 1 else float("nan")
    return {"n": n, "mean": mean, "half": half, "t": mean / se if se > 0 else 0.0}


def compare(pair, runs_a, runs_b, limit):
    a_name, sign, b_name = pair
    seeds = sorted(set(runs_a) & set(runs_b))
    if len(seeds) < 2:
        raise Missing(f"{a_name}, {b_name}: fewer than 2 seeds in both sets of runs")
    a = [column(read_stats(runs_a[s]), a_name, runs_a[s])[-1] for s in seeds]
    b = [sign * column(read_stats(runs_b[s]), b_name, runs_b[s])[-1] for s in seeds]
    d = summary([x - y for x, y in zip(a, b)])
    d.update(a=summary(a), b=summary(b), passed=abs(d["t"]) < limit)
    return d


def table(title, pairs, results, limit):
    lines = [f"**{title}** (pass: |t| < {limit:.2f}, a 1 % family-wise level over {len(pairs)} pairs)", "",
             "| pair | A: mean ± 95 % | ±B: mean ± 95 % | d = A − (±B): mean ± 95 % | t | d / mean A | passed |",
             "|---|---|---|---|---|---|---|"]
    for (a, sign, b), r in zip(pairs, results):
        rel = (abs(r["mean"]) + r["half"]) / abs(r["a"]["mean"]) if r["a"]["mean"] else float("nan")
        lines.append(f"| {a} = {'−' if sign < 0 else ''}{b} | {r['a']['mean']:.5g} ± {r['a']['half']:.2g} | "
                     f"{r['b']['mean']:.5g} ± {r['b']['half']:.2g} | {r['mean']:.3g} ± {r['half']:.2g} | "
                     f"{r['t']:.2f} | ≤ {rel:.1%} | {'yes' if r['passed'] else '**no**'} |")
    return "\n".join(lines) + "\n"


def curves(runs, name, sign):
    """Time and the mean and 95 % half-width over the seeds, per step."""
    series = [(column(rows, "time", run), [sign * v for v in column(rows, name, run)])
              for run in runs.values() for rows in [read_stats(run)]]
    steps = min(len(t) for t, _ in series)
    time = series[0][0][:steps]
    stats = [summary([v[i] for _, v in series]) for i in range(steps)]
    return time, [s["mean"] for s in stats], [s["half"] for s in stats]


def plot(png, pairs, runs, other, title):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, axes = plt.subplots(1, len(pairs), figsize=(4.2 * len(pairs), 3.4), squeeze=False)
    for ax, (a, sign, b) in zip(axes[0], pairs):
        for name, s, style, source in ((a, 1.0, "-", runs), (b, sign, "--", other)):
            t, mean, half = curves(source, name, s)
            ax.plot(t, mean, style, label=("−" if s < 0 else "") + name)
            ax.fill_between(t, [m - h for m, h in zip(mean, half)], [m + h for m, h in zip(mean, half)], alpha=0.25)
        ax.set_xlabel("time (days)")
        ax.set_title(f"{a} vs {'−' if sign < 0 else ''}{b}", fontsize=9)
        ax.legend(fontsize=8)
        ax.grid(alpha=0.3)
    fig.suptitle(f"{title}: probes, mean and 95 % band over {len(runs)} seeds", fontsize=10)
    fig.tight_layout()
    fig.savefig(png, dpi=110)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("study")
    ap.add_argument("--pair", type=parse_pair, action="append", required=True, metavar="A=B")
    ap.add_argument("--case", help="the plain runs' case (default: the only other one)")
    ap.add_argument("--mirror-case", help="the case of the same seeds with growth.mirror_realisation_xy: true")
    ap.add_argument("--against", help="another study whose runs give B (its only case)")
    ap.add_argument("--markdown")
    ap.add_argument("--png")
    args = ap.parse_args()
    try:
        cases = sorted(os.path.basename(c) for c in glob.glob(os.path.join(args.study, "runs", "*")) if os.path.isdir(c))
        plain = args.case or ([c for c in cases if c != args.mirror_case] + [None])[0]
        if plain is None or (not args.case and len([c for c in cases if c != args.mirror_case]) != 1):
            raise Missing(f"{args.study}: give --case (cases: {', '.join(cases) or 'none'})")
        runs = case_runs(args.study, plain)
        other = only_case_runs(args.against) if args.against else runs
        limit = student_t_quantile(1 - FAMILY_ALPHA / len(args.pair) / 2, len(set(runs) & set(other)) - 1)
        results = [compare(p, runs, other, limit) for p in args.pair]
        title = f"Against {args.against}" if args.against else "Independent seeds"
        text = table(f"{title} ({len(set(runs) & set(other))} seeds, case {plain})", args.pair, results, limit)
        passed = all(r["passed"] for r in results)
        if args.mirror_case:
            mirrored = case_runs(args.study, args.mirror_case)
            pairs_limit = student_t_quantile(1 - FAMILY_ALPHA / len(args.pair) / 2, len(set(runs) & set(mirrored)) - 1)
            mirror = [compare(p, runs, mirrored, pairs_limit) for p in args.pair]
            text += "\n" + table(f"Mirror pairs (B from the seed's mirror image, case {args.mirror_case})",
                                 args.pair, mirror, pairs_limit)
            passed = passed and all(r["passed"] for r in mirror)
        if args.png:
            plot(args.png, args.pair, runs, other, os.path.basename(os.path.normpath(args.study)))
    except (Missing, OSError, KeyError, ValueError) as e:
        print(f"scene_symmetry: {e}", file=sys.stderr)
        return 2
    print(text)
    if args.markdown:
        with open(args.markdown, "w") as f:
            f.write(f"<!-- made by tools/scene_symmetry.py {args.study} (see docs/scenes.md) -->\n\n{text}")
    return 0 if passed else 1


if __name__ == "__main__":
    sys.exit(main())
