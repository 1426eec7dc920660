"""A study's numbers from its runs' summary.json files: per case mean ± SD and the 95 % Student-t
interval over the seeds; Δ against the reference case; for a one-at-a-time design the normalised
sensitivity S = (% change of the metric) / (% change of the parameter) (Edgar et al. 2015, Fig. 9);
tables (Markdown, CSV, JSON) and plots.

A run that did not complete is never averaged silently: the case's n says how many seeds made
its numbers and the summary says INCOMPLETE with the missing runs.
"""
import csv
import json
import math
import os
import sys

from .job import OnDisk
from .spec import lookup


def metric(summary, dotted):
    value = lookup(summary or {}, dotted)
    return value if isinstance(value, (int, float)) and not isinstance(value, bool) else None


def mean_sd(values):
    n = len(values)
    if n == 0:
        return None, None
    mean = sum(values) / n
    return mean, (math.sqrt(sum((v - mean) ** 2 for v in values) / (n - 1)) if n > 1 else None)


def student_t_cdf(t, dof):
    """P(T <= t) for Student's t with dof degrees of freedom, through the regularised incomplete
    beta function I_x(dof/2, 1/2) with x = dof / (dof + t²) (continued fraction, Lentz)."""
    x = dof / (dof + t * t)
    tail = 0.5 * regularised_beta(x, dof / 2, 0.5)
    return 1 - tail if t > 0 else tail


def regularised_beta(x, a, b):
    if x <= 0:
        return 0.0
    if x >= 1:
        return 1.0
    front = math.exp(math.lgamma(a + b) - math.lgamma(a) - math.lgamma(b) + a * math.log(x) + b * math.log(1 - x))
    if x > (a + 1) / (a + b + 2):
        return 1 - regularised_beta(1 - x, b, a)
    tiny, c, d = 1e-300, 1.0, 1 - (a + b) * x / (a + 1)
    d = 1 / (d if abs(d) > tiny else tiny)
    result = d
    for m in range(1, 300):
        for numerator in (m * (b - m) * x / ((a + 2 * m - 1) * (a + 2 * m)),
                          -(a + m) * (a + b + m) * x / ((a + 2 * m) * (a + 2 * m + 1))):
            d = 1 + numerator * d
            d = 1 / (d if abs(d) > tiny else tiny)
            c = 1 + numerator / c
            c = c if abs(c) > tiny else tiny
            result *= c * d
        if abs(c * d - 1) < 1e-15:
            break
    return front * result / a


def student_t_quantile(p, dof):
    """t with P(T <= t) = p, by bisection on the CDF (monotone), to 1e-12."""
    lo, hi = 0.0, 1.0
    while student_t_cdf(hi, dof) < p:
        hi *= 2
    for _ in range(200):
        mid = (lo + hi) / 2
        if student_t_cdf(mid, dof) < p:
            lo = mid
        else:
            hi = mid
        if hi - lo < 1e-12:
            break
    return (lo + hi) / 2


def pareto(points):
    """Indices of the non-dominated (cost, error) points, by cost: nothing both cheaper and more accurate."""
    front = []
    for i, (c, e) in enumerate(points):
        if not any((c2 <= c and e2 <= e) and (c2 < c or e2 < e) for j, (c2, e2) in enumerate(points) if j != i):
            front.append(i)
    return sorted(front, key=lambda i: points[i][0])


def interval95(values):
    """(low, high) of the 95 % t-interval of the mean, or None below two values."""
    mean, sd = mean_sd(values)
    if sd is None:
        return None
    half = student_t_quantile(0.975, len(values) - 1) * sd / math.sqrt(len(values))
    return mean - half, mean + half


def band(values):
    """A seed band: n, mean, SD, standard error, the 95 % t half-width of the mean (half95) and
    that interval as (low, high) (ci95; None below two values, like sd, se and half95)."""
    n = len(values)
    mean, sd = mean_sd(values)
    se = sd / math.sqrt(n) if sd is not None else None
    half = student_t_quantile(0.975, n - 1) * se if se is not None else None
    return {"n": n, "mean": mean, "sd": sd, "se": se, "half95": half,
            "ci95": (mean - half, mean + half) if half is not None else None}


def collect(plans, metrics):
    """One row per run: case, seed, status, the metrics (None unless completed)."""
    rows = []
    for plan in plans:
        disk = OnDisk(plan["run_dir"])
        ok = disk.status == "completed"
        row = {"case": plan["case"], "seed": plan["seed"], "status": disk.status, "run_dir": plan["run_dir"]}
        for m in metrics:
            row[m] = metric(disk.summary, m) if ok else None
        rows.append(row)
    return rows


def aggregate(cases, reference, metrics, rows):
    out = {}
    for case in cases:
        mine = [r for r in rows if r["case"] == case["name"]]
        done = [r for r in mine if r["status"] == "completed"]
        entry = {"runs": len(mine), "completed": len(done), "overrides": case["set"], "meta": case["meta"],
                 "metrics": {}}
        for m in metrics:
            values = [r[m] for r in done if r[m] is not None]
            mean, sd = mean_sd(values)
            entry["metrics"][m] = {"mean": mean, "sd": sd, "n": len(values), "ci95": interval95(values)}
        out[case["name"]] = entry
    if reference:
        for entry in out.values():
            for m, s in entry["metrics"].items():
                r = out[reference]["metrics"][m]["mean"]
                s["relative_to_reference"] = (s["mean"] / r - 1) if (s["mean"] is not None and r) else None
    return out


def sensitivities(cases, reference, metrics, rows):
    """For each one-at-a-time case and metric: S from the case means, and the mean and 95 % interval
    of the per-seed S (seed s of the case against seed s of the baseline: the design is paired)."""
    table = []
    base = {r["seed"]: r for r in rows if r["case"] == reference and r["status"] == "completed"}
    for case in cases:
        meta = case["meta"]
        if meta.get("design") != "one_at_a_time":
            continue
        mine = [r for r in rows if r["case"] == case["name"] and r["status"] == "completed"]
        for m in metrics:
            case_mean = mean_sd([r[m] for r in mine if r[m] is not None])[0]
            base_mean = mean_sd([r[m] for r in base.values() if r[m] is not None])[0]
            paired = [(r[m] / base[r["seed"]][m] - 1) / meta["fraction"] for r in mine
                      if r["seed"] in base and r[m] is not None and base[r["seed"]][m]]
            s = ((case_mean / base_mean - 1) / meta["fraction"]) if case_mean is not None and base_mean else None
            table.append({"parameter": meta["parameter"], "key": meta["key"], "fraction": meta["fraction"],
                          "value": meta["value"], "metric": m, "sensitivity": s, "paired_n": len(paired),
                          "paired_ci95": interval95(paired)})
    return table


def fmt(v):
    """Four significant digits; thousands as plain integers (10,204 rather than 1.02e+04)."""
    if v is None:
        return "—"
    if isinstance(v, int) or abs(v) >= 1000:
        return f"{v:,.0f}"
    if v != 0 and abs(v) < 1e-3:
        return f"{v:.3e}"
    return f"{v:.4g}"


def interval_text(ci):
    return "—" if ci is None else f"[{fmt(ci[0])}, {fmt(ci[1])}]"


def write_outputs(study, out, cases, reference, rows, oat_metrics):
    failed = [r for r in rows if r["status"] != "completed"]
    metrics = study["metrics"]
    summary = aggregate(cases, reference, metrics, rows)
    sens = sensitivities(cases, reference, oat_metrics, rows) if reference else []
    with open(os.path.join(out, "results.csv"), "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["case", "seed", "status"] + metrics + ["run_dir"])
        for r in rows:
            w.writerow([r["case"], r["seed"], r["status"]] + ["" if r[m] is None else repr(r[m]) for m in metrics]
                       + [r["run_dir"]])
    with open(os.path.join(out, "summary.json"), "w") as f:
        json.dump({"study": study["name"], "base": study["base"], "seeds": study["seeds"], "reference": reference,
                   "complete": not failed, "failed_runs": [f"{r['case']}/seed{r['seed']} ({r['status']})" for r in failed],
                   "cases": summary, "sensitivity": sens}, f, indent=2)
    lines = [f"# Study {study['name']}", ""]
    if failed:
        lines += [f"**INCOMPLETE: {len(failed)} of {len(rows)} runs did not complete** "
                  f"({', '.join(r['case'] + '/seed' + str(r['seed']) + ' ' + r['status'] for r in failed)}); "
                  "the affected means are over fewer seeds (n column).", ""]
    lines += [f"Base `{study['base']}`, seeds {study['seeds']}; mean ± SD over the seeds (n = completed runs), "
              "95 % t-interval of the mean in brackets."]
    if reference:
        lines += [f"Δ = mean relative to the case `{reference}`."]
    lines += [""]
    header = ["case", "overrides", "n"]
    for m in metrics:
        header += [m, "95 % CI"] + (["Δ"] if reference else [])
    lines += ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    common = study["common"]
    for name, entry in summary.items():
        over = ", ".join(f"{k}={json.dumps(v)}" for k, v in entry["overrides"].items()
                         if k not in common or common[k] != v) or "—"
        cells = [name, over, f"{entry['completed']}/{entry['runs']}"]
        for m in metrics:
            s = entry["metrics"][m]
            cells.append("—" if s["mean"] is None else f"{fmt(s['mean'])} ± {fmt(s['sd'])}")
            cells.append(interval_text(s["ci95"]))
            if reference:
                d = s.get("relative_to_reference")
                cells.append("—" if d is None else f"{d * 100:+.1f} %")
        lines.append("| " + " | ".join(cells) + " |")
    if sens:
        lines += ["", "## Normalised sensitivity", "",
                  "S = (% change of the metric) / (% change of the parameter), from the case means; "
                  "the interval is the 95 % t-interval of the per-seed (paired) S.", "",
                  "| parameter | change | value | " + " | ".join(f"S {m} | 95 % CI" for m in oat_metrics) + " |",
                  "|" + "---|" * (3 + 2 * len(oat_metrics))]
        for (parameter, fraction) in dict.fromkeys((s["parameter"], s["fraction"]) for s in sens):
            mine = {s["metric"]: s for s in sens if s["parameter"] == parameter and s["fraction"] == fraction}
            first = next(iter(mine.values()))
            cells = [parameter, f"{fraction * 100:+g} %", fmt(first["value"])]
            for m in oat_metrics:
                cells += [("—" if mine[m]["sensitivity"] is None else f"{mine[m]['sensitivity']:+.3f}"),
                          interval_text(mine[m]["paired_ci95"])]
            lines.append("| " + " | ".join(cells) + " |")
    with open(os.path.join(out, "summary.md"), "w") as f:
        f.write("\n".join(lines) + "\n")
    plot(study, out, summary, rows, metrics)
    if sens:
        plot_sensitivity(study, out, sens, oat_metrics)
    return failed


def pyplot():
    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
        return plt
    except ImportError:
        print("study: matplotlib not found (apt-get install python3-matplotlib): no plot", file=sys.stderr)
        return None


def finish_cost_error_chart(fig, ax, xlabel, ylabel, title, png, legend_size=8):
    """The cost-against-error charts' common frame: log-log axes, labels, grid, legend, saved PNG."""
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    ax.set_title(title, fontsize=9)
    ax.grid(alpha=0.3, which="both")
    ax.legend(fontsize=legend_size)
    fig.tight_layout()
    fig.savefig(png, dpi=110)


def numeric_axis(summary):
    """The one numeric parameter all cases differ in, or None: (label, {case: x}).
    A one-at-a-time design has its own chart; a factorial one with one numeric dimension and
    listed cases that all set the same single numeric key get a numeric axis."""
    metas = [e["meta"] for e in summary.values()]
    if all(m.get("design") == "factorial" for m in metas):
        labels = list(metas[0]["values"])
        numeric = [l for l in labels if all(isinstance(m["values"][l], (int, float)) and
                                            not isinstance(m["values"][l], bool) for m in metas)]
        if len(labels) == 1 and numeric:
            return numeric[0], {n: e["meta"]["values"][numeric[0]] for n, e in summary.items()}
        return None
    varied = {}
    for name, entry in summary.items():
        keys = [k for k, v in entry["overrides"].items()
                if any(other["overrides"].get(k) != v for other in summary.values())]
        if len(keys) != 1:
            return None
        varied[name] = (keys[0], entry["overrides"][keys[0]])
    keys = {k for k, _ in varied.values()}
    if len(keys) == 1 and all(isinstance(v, (int, float)) and not isinstance(v, bool) for _, v in varied.values()):
        return keys.pop(), {n: v for n, (_, v) in varied.items()}
    return None


def plot(study, out, summary, rows, metrics):
    plt = pyplot()
    if plt is None:
        return
    names = list(summary)
    axis = numeric_axis(summary)
    fig, axes = plt.subplots(1, len(metrics), figsize=(4 * len(metrics), 3.4), squeeze=False)
    for ax, m in zip(axes[0], metrics):
        for i, name in enumerate(names):
            x = axis[1][name] if axis else i
            s = summary[name]["metrics"][m]
            points = [r[m] for r in rows if r["case"] == name and r[m] is not None]
            ax.plot([x] * len(points), points, "o", color="0.6", markersize=4)
            if s["mean"] is not None:
                ax.errorbar([x], [s["mean"]], yerr=[s["sd"] or 0], fmt="s", color="C0", capsize=4)
        if axis:
            ax.set_xlabel(axis[0])
        else:
            ax.set_xticks(range(len(names)))
            ax.set_xticklabels(names, rotation=30, ha="right", fontsize=8)
        ax.set_title(m, fontsize=10)
        ax.grid(alpha=0.3)
    fig.suptitle(f"study {study['name']}: mean ± SD (squares), seeds (dots)", fontsize=10)
    fig.tight_layout()
    fig.savefig(os.path.join(out, "summary.png"), dpi=110)
    plt.close(fig)


def plot_sensitivity(study, out, sens, oat_metrics):
    """Fig. 9 of the paper: per parameter, one bar per (metric, change); and beside it each metric's
    % change against the parameter's % change on numeric axes."""
    plt = pyplot()
    if plt is None:
        return
    parameters = list(dict.fromkeys(s["parameter"] for s in sens))
    fractions = sorted(set(s["fraction"] for s in sens))
    bars = [(m, f) for m in oat_metrics for f in fractions]
    width = 0.8 / len(bars)
    fig, (ax, ax2) = plt.subplots(1, 2, figsize=(11, 3.8), gridspec_kw={"width_ratios": [3, 2]})
    for j, (m, f) in enumerate(bars):
        heights = [next((s["sensitivity"] for s in sens if s["parameter"] == p and s["metric"] == m
                         and s["fraction"] == f), None) for p in parameters]
        xs = [i - 0.4 + (j + 0.5) * width for i in range(len(parameters))]
        color = plt.cm.Blues(0.35 + 0.6 * fractions.index(f) / max(1, len(fractions) - 1)) if m == oat_metrics[0] \
            else plt.cm.Oranges(0.35 + 0.6 * fractions.index(f) / max(1, len(fractions) - 1))
        ax.bar(xs, [h if h is not None else 0 for h in heights], width, color=color, edgecolor="0.2",
               linewidth=0.4, label=f"{m.split('.')[-1]} {f * 100:+g} %")
    ax.axhline(0, color="0.3", linewidth=0.6)
    ax.set_xticks(range(len(parameters)))
    ax.set_xticklabels(parameters)
    ax.set_ylabel("normalised sensitivity S")
    ax.set_title("% change of the metric / % change of the parameter", fontsize=9)
    ax.legend(fontsize=7, ncol=2)
    ax.grid(axis="y", alpha=0.3)
    for i, p in enumerate(parameters):
        for m, style in zip(oat_metrics, ("-o", "--s", ":^")):
            points = sorted([(0.0, 0.0)] + [(s["fraction"] * 100, s["sensitivity"] * s["fraction"] * 100) for s in sens
                                            if s["parameter"] == p and s["metric"] == m and s["sensitivity"] is not None])
            if len(points) > 1:
                ax2.plot([x for x, _ in points], [y for _, y in points], style, markersize=3, color=f"C{i % 10}",
                         label=f"{p} ({m.split('.')[-1]})" if m == oat_metrics[0] else None)
    ax2.set_xlabel("change of the parameter (%)")
    ax2.set_ylabel(f"change of {oat_metrics[0].split('.')[-1]} (%), others dashed")
    ax2.legend(fontsize=7, ncol=2)
    ax2.grid(alpha=0.3)
    fig.suptitle(f"study {study['name']}: normalised sensitivity (Edgar et al. 2015, Fig. 9)", fontsize=10)
    fig.tight_layout()
    fig.savefig(os.path.join(out, "sensitivity.png"), dpi=110)
    plt.close(fig)
