#!/usr/bin/python3
"""Model error by distribution: every setting of a study against its reference setting, seed by
seed, on the day-6 results (contraction and alignment), with the mechanics cost of a run.

The coupled model is chaotic: a setting's error does not show as a difference of one run from
another, which is mostly seed noise, but as a shift of the seed band. Runs of one seed share their
random stream and stay correlated for a while, so each setting is compared with the reference
*paired by seed*: the mean of the per-seed differences with its 95 % t-interval. A shift whose
interval holds 0 is not resolved by these seeds (the table says so); its interval is then the
bound the seeds put on the setting's error.

  tools/model_error.py STUDY [--reference NAME] [--markdown F] [--png F] [--json F]

STUDY is a study folder of tools/study.py (runs/CASE/seedN/summary.json). Every case must have
finished every seed the reference has (a missing or failed run stops the report, naming it).
Metrics: two of the box's strains, ε_yy and ε_zz unless --strains names others (summary
probes.eyy / probes.ezz), the paired shift of the run's wall time, the alignment histogram (each bin's
paired shift; the table gives the largest |t| over the bins and that bin's shift), and the cost:
the mechanics service's compute seconds per run (the study runs one thread per run)."""
import argparse
import glob
import json
import math
import os
import re
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from angio_study.analysis import band, finish_cost_error_chart, pareto, pyplot  # noqa: E402


class ReportError(Exception):
    pass


def read_case(folder):
    """{seed: summary} of one case's runs; a run that did not complete is an error."""
    runs = {}
    for run in sorted(glob.glob(os.path.join(folder, "seed*"))):
        m = re.search(r"seed(\d+)$", run)
        if not m:
            continue
        path = os.path.join(run, "summary.json")
        if not os.path.exists(path):
            raise ReportError(f"{run}: no summary.json (not run, or still running)")
        with open(path) as f:
            summary = json.load(f)
        if summary.get("status") != "completed":
            raise ReportError(f"{run}: status {summary.get('status')!r}, not completed")
        runs[int(m.group(1))] = summary
    if not runs:
        raise ReportError(f"{folder}: no runs")
    return runs


def values(summary, strains):
    w = summary["wall_time_s"]
    return {**{k: summary["probes"][k] for k in strains},
            "alignment": summary["alignment_histogram"]["fractions"],
            "mechanics_s": w["mechanics_compute"], "total_s": w["total"]}


def paired(case, reference, key):
    return band([case[s][key] - reference[s][key] for s in sorted(reference)])


def alignment_shift(case, reference):
    """The bin whose paired shift has the largest |t|: (bin, band of its shift, |t|)."""
    bins = len(next(iter(reference.values()))["alignment"])
    best = None
    for b in range(bins):
        d = band([case[s]["alignment"][b] - reference[s]["alignment"][b] for s in sorted(reference)])
        t = abs(d["mean"]) / d["se"] if d["se"] else (math.inf if d["mean"] else 0.0)
        if best is None or t > best[2]:
            best = (b, d, t)
    return best


def analyse(study, reference_name, strains=("eyy", "ezz")):
    root = os.path.join(study, "runs")
    names = sorted(os.listdir(root)) if os.path.isdir(root) else []
    if reference_name not in names:
        raise ReportError(f"{study}: no case '{reference_name}' (cases: {', '.join(names) or 'none'})")
    data = {n: {s: values(v, strains) for s, v in read_case(os.path.join(root, n)).items()} for n in names}
    ref = data[reference_name]
    rows = []
    for name in [reference_name] + [n for n in names if n != reference_name]:
        case = data[name]
        missing = sorted(set(ref) - set(case))
        if missing:
            raise ReportError(f"{study}: case '{name}' lacks seeds {missing} of the reference")
        common = {s: case[s] for s in ref}
        b, shift, t = alignment_shift(common, ref)
        row = {"name": name, "seeds": sorted(ref), "strains": list(strains),
               "mechanics_s": band([c["mechanics_s"] for c in common.values()])["mean"],
               "total_s": band([c["total_s"] for c in common.values()])["mean"],
               "d_total_s": paired(common, ref, "total_s"),
               "alignment_bin": b, "alignment_shift": shift, "alignment_t": t}
        for k in strains:
            row[k] = band([c[k] for c in common.values()])
            row["d_" + k] = paired(common, ref, k)
        rows.append(row)
    return rows


def resolved(d):
    return d["ci95"] is not None and (d["ci95"][0] > 0 or d["ci95"][1] < 0)


def fmt_band(b, digits=4):
    return f"{b['mean']:.{digits}f} ± {b['half95']:.{digits}f}" if b["half95"] is not None else f"{b['mean']:.{digits}f}"


def markdown(rows, study):
    ref = rows[0]
    a, b2 = ref["strains"]
    ea, eb = "ε_" + a[1:], "ε_" + b2[1:]
    lines = [f"<!-- made by tools/model_error.py {study} -->", "",
             f"Seeds {', '.join(map(str, ref['seeds']))}; Δ = the setting minus `{ref['name']}`, paired by seed, "
             "mean ± 95 % t-interval; 'resolved' = the interval excludes 0.", "",
             f"| setting | mechanics s per run | total s per run | Δ total s, paired | {ea} | Δ{ea} | {eb} | Δ{eb} | "
             "alignment: bin with the largest paired \\|t\\| | its shift | \\|t\\| |",
             "|---|---|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        is_ref = r is ref
        d_yy = "—" if is_ref else fmt_band(r["d_" + a]) + (" (resolved)" if resolved(r["d_" + a]) else "")
        d_zz = "—" if is_ref else fmt_band(r["d_" + b2]) + (" (resolved)" if resolved(r["d_" + b2]) else "")
        d_t = "—" if is_ref else fmt_band(r["d_total_s"], 1) + (" (resolved)" if resolved(r["d_total_s"]) else "")
        b = r["alignment_bin"]
        lo, hi = 10 * b, 10 * (b + 1)
        shift = "—" if is_ref else fmt_band(r["alignment_shift"])
        t = "—" if is_ref else f"{r['alignment_t']:.1f}"
        lines.append(f"| {r['name']} | {r['mechanics_s']:.1f} | {r['total_s']:.1f} | {d_t} | {fmt_band(r[a])} | {d_yy} | "
                     f"{fmt_band(r[b2])} | {d_zz} | {'—' if is_ref else f'{lo}–{hi}°'} | {shift} | {t} |")
    return "\n".join(lines) + "\n"


def plot(rows, png, title):
    """Cost against the 95 % bound on the first strain's |Δε| (the point), with the mean shift below it (the open
    marker): with five seeds most shifts are not resolved, and the bound is what they establish,
    so the front is drawn on the bounds."""
    plt = pyplot()
    if plt is None:
        return
    ref = rows[0]
    fig, ax = plt.subplots(figsize=(8, 5.2))
    first = ref["strains"][0]
    scale = abs(ref[first]["mean"])
    others = rows[1:]
    bounds = [(r["mechanics_s"], (abs(r["d_" + first]["mean"]) + r["d_" + first]["half95"]) / scale) for r in others]
    front = pareto(bounds)
    ax.plot([bounds[i][0] for i in front], [bounds[i][1] for i in front], "k--", lw=1,
            label="non-dominated front (95 % bounds)")
    for r, (c, bound) in zip(others, bounds):
        mean = max(abs(r["d_" + first]["mean"]) / scale, 1e-4)
        style = dict(marker="*", s=160, c="tab:red") if r["name"] == "default" else dict(marker="o", s=40, c="tab:blue")
        ax.scatter([c], [bound], zorder=3, **style)
        ax.scatter([c], [mean], zorder=3, marker="o", s=18, facecolors="none", edgecolors="tab:gray")
        ax.plot([c, c], [mean, bound], c="tab:gray", lw=1)
        ax.annotate(r["name"], (c, bound), textcoords="offset points", xytext=(5, 4), fontsize=7)
    noise = ref[first]["sd"] / scale
    label = "ε_" + first[1:]
    ax.axhline(noise, color="tab:green", lw=1, ls=":", label=f"seed SD of {label} ({noise:.3f} of the mean)")
    ax.axvline(ref["mechanics_s"], color="tab:orange", lw=1, ls=":", label=f"reference's cost ({ref['mechanics_s']:.0f} s)")
    finish_cost_error_chart(fig, ax, "mechanics compute seconds per run (one thread)",
                            f"|Δ day-6 {label}| / reference mean: 95 % bound (dot), mean (circle)", title, png, 7)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("study")
    ap.add_argument("--reference", default="reference")
    ap.add_argument("--markdown")
    ap.add_argument("--png")
    ap.add_argument("--json")
    ap.add_argument("--strains", default="eyy,ezz",
                    help="the two summary probes to compare, the first charted (SAC contracts along x and z: exx,ezz)")
    args = ap.parse_args()
    strains = tuple(args.strains.split(","))
    if len(strains) != 2:
        ap.error("--strains takes two probe names, e.g. eyy,ezz")
    try:
        rows = analyse(args.study, args.reference, strains)
    except ReportError as e:
        print(f"model_error: {e}", file=sys.stderr)
        return 2
    text = markdown(rows, args.study)
    print(text)
    if args.markdown:
        with open(args.markdown, "w") as f:
            f.write(text)
    if args.json:
        with open(args.json, "w") as f:
            json.dump(rows, f, indent=1)
    if args.png:
        plot(rows, args.png, f"model error by distribution, {os.path.basename(os.path.normpath(args.study))}: "
                             f"{len(rows[0]['seeds'])} paired seeds")
    return 0


if __name__ == "__main__":
    sys.exit(main())
