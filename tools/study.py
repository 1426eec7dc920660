#!/usr/bin/python3
"""Run a study: one base config, several cases (sets of --set overrides) and several seeds; one
angio-run per (case, seed), then a table of chosen summary.json metrics with mean and SD per case.

  tools/study.py STUDY.yaml [--out DIR] [--angio-run PATH] [--dry-run]

Why a driver: a mesh-convergence or sensitivity statement needs several seeds per case (the growth
model is chaotic: docs/validation.md), the same overrides applied the same way, and a record of
which runs a table came from. Runs go to OUT/CASE/seedN (angio-run's own run directories); a
completed one is reused, so an interrupted study resumes where it stopped. Every case's config is
checked with angio-run --dry-run before the first run starts. A run that failed is
reported and the study exits with status 1: its summary says INCOMPLETE and which runs are
missing rather than averaging what happens to be there.

The study file (paths relative to it; docs/validation.md has the studies of this repository):

  base: ../lac.yaml
  seeds: [1, 2, 3]
  metrics: [contraction.eyy, contraction.ezz, counts.stress_sprouts, wall_time_s.total]
  reference: paper            # optional: the case the others are compared with
  set: {mechanics.backend_properties.threads: 2}   # optional: overrides for every case
  cases:
    - {name: coarse, set: {domain.divisions: [14, 4, 2]}}
    - {name: paper}
"""
import argparse
import csv
import json
import math
import os
import subprocess
import sys
import time

import yaml

STUDY_KEYS = {"base", "seeds", "metrics", "reference", "set", "cases"}
CASE_KEYS = {"name", "set"}


class StudyError(Exception):
    pass


def located(node, path, message):
    mark = node.start_mark
    return StudyError(f"{path}:{mark.line + 1}:{mark.column + 1}: {message}")


def _plain(node):
    """A composed YAML node as Python data (SafeLoader's types)."""
    if isinstance(node, yaml.MappingNode):
        return {k.value: _plain(v) for k, v in node.value}
    if isinstance(node, yaml.SequenceNode):
        return [_plain(v) for v in node.value]
    loader = yaml.SafeLoader("")
    return loader.construct_object(node, deep=True)


def mapping(node, path, what, allowed):
    if not isinstance(node, yaml.MappingNode):
        raise located(node, path, f"{what} must be a map")
    items = {}
    for k, v in node.value:
        if k.value not in allowed:
            raise located(k, path, f"{what}: unknown key '{k.value}' (allowed: {', '.join(sorted(allowed))})")
        items[k.value] = v
    return items


def overrides(node, path, what):
    if node is None:
        return {}
    if not isinstance(node, yaml.MappingNode):
        raise located(node, path, f"{what} must be a map of key.path: value")
    return {k.value: _plain(v) for k, v in node.value}


def load_study(path):
    """The study file, checked, with every error naming its file, line and column."""
    try:
        with open(path) as f:
            root = yaml.compose(f, Loader=yaml.SafeLoader)
    except OSError as e:
        raise StudyError(f"{path}: {e.strerror}")
    except yaml.YAMLError as e:
        raise StudyError(f"{path}: {e}")
    if root is None:
        raise StudyError(f"{path}: empty study file")
    top = mapping(root, path, "the study", STUDY_KEYS)
    for key in ("base", "seeds", "metrics", "cases"):
        if key not in top:
            raise located(root, path, f"missing '{key}'")
    here = os.path.dirname(os.path.abspath(path))
    base = _plain(top["base"])
    if not isinstance(base, str):
        raise located(top["base"], path, "base must be the path of a run config")
    base = os.path.normpath(os.path.join(here, base))
    if not os.path.isfile(base):
        raise located(top["base"], path, f"base config {base} does not exist")
    seeds = _plain(top["seeds"])
    if not (isinstance(seeds, list) and seeds and all(isinstance(s, int) and s >= 0 for s in seeds)):
        raise located(top["seeds"], path, "seeds must be a non-empty list of integers >= 0")
    if len(set(seeds)) != len(seeds):
        raise located(top["seeds"], path, "seeds must not repeat")
    metrics = _plain(top["metrics"])
    if not (isinstance(metrics, list) and metrics and all(isinstance(m, str) for m in metrics)):
        raise located(top["metrics"], path, "metrics must be a non-empty list of summary.json paths")
    common = overrides(top.get("set"), path, "set")
    if not isinstance(top["cases"], yaml.SequenceNode) or not top["cases"].value:
        raise located(top["cases"], path, "cases must be a non-empty list")
    cases = []
    for node in top["cases"].value:
        case = mapping(node, path, "a case", CASE_KEYS)
        if "name" not in case:
            raise located(node, path, "a case needs a name")
        name = str(_plain(case["name"]))
        if not name or "/" in name or name.startswith("."):
            raise located(case["name"], path, f"case name '{name}' must be a plain folder name")
        if any(c["name"] == name for c in cases):
            raise located(case["name"], path, f"case '{name}' appears twice")
        cases.append({"name": name, "set": {**common, **overrides(case.get("set"), path, f"case {name}: set")}})
    reference = None
    if "reference" in top:
        reference = str(_plain(top["reference"]))
        if reference not in [c["name"] for c in cases]:
            raise located(top["reference"], path, f"reference '{reference}' is not one of the cases")
    name = os.path.splitext(os.path.basename(path))[0]
    return {"name": name, "base": base, "seeds": seeds, "metrics": metrics, "cases": cases,
            "reference": reference}


def set_argument(key, value):
    """key=value for angio-run --set, the value as YAML flow text."""
    text = yaml.safe_dump(value, default_flow_style=True).strip()
    if text.endswith("\n..."):
        text = text[: -len("\n...")]
    if text.endswith("..."):
        text = text[:-3].strip()
    return f"{key}={text}"


def summary_of(run_dir):
    try:
        with open(os.path.join(run_dir, "summary.json")) as f:
            return json.load(f)
    except (OSError, ValueError):
        return None


def metric(summary, dotted):
    value = summary
    for part in dotted.split("."):
        if not isinstance(value, dict) or part not in value:
            return None
        value = value[part]
    return value if isinstance(value, (int, float)) and not isinstance(value, bool) else None


def check_cases(study, angio_run):
    """angio-run --dry-run of every case first: a bad override fails the study before any run,
    with angio-run's own --set:key: reason message."""
    for case in study["cases"]:
        command = [angio_run, study["base"], "--dry-run", "--set", f"run.seed={study['seeds'][0]}"]
        for key, value in case["set"].items():
            command += ["--set", set_argument(key, value)]
        result = subprocess.run(command, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
        if result.returncode != 0:
            raise StudyError(f"case {case['name']}: angio-run rejects its config:\n{result.stderr.strip()}")


def run_all(study, out, angio_run, dry_run):
    """Runs (or reuses) every (case, seed); returns a list of result rows."""
    rows = []
    total = len(study["cases"]) * len(study["seeds"])
    index = 0
    for case in study["cases"]:
        for seed in study["seeds"]:
            index += 1
            run_dir = os.path.join(out, case["name"], f"seed{seed}")
            command = [angio_run, study["base"], "--progress", "quiet", "--set", f"run.output_dir={run_dir}",
                       "--set", f"run.seed={seed}"]
            for key, value in case["set"].items():
                command += ["--set", set_argument(key, value)]
            label = f"[{index}/{total}] {case['name']} seed {seed}"
            if dry_run:
                print(label + ": " + " ".join(command))
                continue
            summary = summary_of(run_dir)
            if summary is not None and summary.get("status") == "completed":
                print(f"{label}: reused {run_dir}", flush=True)
            else:
                for leftover in (run_dir, run_dir + ".partial"):
                    if os.path.exists(leftover):
                        raise StudyError(f"{leftover} exists but is not a completed run: remove it to rerun")
                os.makedirs(os.path.dirname(run_dir), exist_ok=True)
                print(f"{label}: running ...", end="", flush=True)
                started = time.monotonic()
                with open(run_dir + ".log", "w") as log:
                    status = subprocess.run(command, stdout=log, stderr=subprocess.STDOUT).returncode
                summary = summary_of(run_dir)
                state = summary.get("status", "?") if summary else "no summary"
                print(f" {time.monotonic() - started:.0f} s, {state}" +
                      ("" if status == 0 else f" (exit {status}, log {run_dir}.log)"), flush=True)
            ok = summary is not None and summary.get("status") == "completed"
            row = {"case": case["name"], "seed": seed, "status": summary.get("status") if summary else "missing",
                   "run_dir": run_dir}
            for m in study["metrics"]:
                row[m] = metric(summary, m) if ok else None
            rows.append(row)
    return rows


def mean_sd(values):
    n = len(values)
    if n == 0:
        return None, None
    mean = sum(values) / n
    sd = math.sqrt(sum((v - mean) ** 2 for v in values) / (n - 1)) if n > 1 else 0.0
    return mean, sd


def aggregate(study, rows):
    cases = {}
    for case in study["cases"]:
        mine = [r for r in rows if r["case"] == case["name"]]
        done = [r for r in mine if r["status"] == "completed"]
        entry = {"runs": len(mine), "completed": len(done), "overrides": case["set"], "metrics": {}}
        for m in study["metrics"]:
            values = [r[m] for r in done if r[m] is not None]
            mean, sd = mean_sd(values)
            entry["metrics"][m] = {"mean": mean, "sd": sd, "n": len(values)}
        cases[case["name"]] = entry
    ref = study["reference"]
    if ref:
        for name, entry in cases.items():
            for m, s in entry["metrics"].items():
                r = cases[ref]["metrics"][m]["mean"]
                s["relative_to_reference"] = (s["mean"] / r - 1) if (s["mean"] is not None and r) else None
    return cases


def fmt(v):
    """Four significant digits; thousands as plain integers (10,204 rather than 1.02e+04)."""
    if v is None:
        return "—"
    if isinstance(v, int) or abs(v) >= 1000:
        return f"{v:,.0f}"
    if v != 0 and abs(v) < 1e-3:
        return f"{v:.3e}"
    return f"{v:.4g}"


def write_outputs(study, out, rows, cases):
    failed = [r for r in rows if r["status"] != "completed"]
    with open(os.path.join(out, "results.csv"), "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["case", "seed", "status"] + study["metrics"] + ["run_dir"])
        for r in rows:
            w.writerow([r["case"], r["seed"], r["status"]] + ["" if r[m] is None else repr(r[m]) for m in study["metrics"]]
                       + [r["run_dir"]])
    with open(os.path.join(out, "summary.json"), "w") as f:
        json.dump({"study": study["name"], "base": study["base"], "seeds": study["seeds"],
                   "reference": study["reference"], "complete": not failed,
                   "failed_runs": [f"{r['case']}/seed{r['seed']}" for r in failed], "cases": cases}, f, indent=2)
    lines = [f"# Study {study['name']}", ""]
    if failed:
        lines += [f"**INCOMPLETE: {len(failed)} of {len(rows)} runs did not complete** "
                  f"({', '.join(r['case'] + '/seed' + str(r['seed']) for r in failed)}); "
                  "the affected means are over fewer seeds (n column).", ""]
    lines += [f"Base `{study['base']}`, seeds {study['seeds']}; mean ± SD over the seeds (n = completed runs)."]
    if study["reference"]:
        lines += [f"Δ = mean relative to the case `{study['reference']}`."]
    lines += [""]
    header = ["case", "overrides", "n"]
    for m in study["metrics"]:
        header += [m] + (["Δ"] if study["reference"] else [])
    lines += ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    for name, entry in cases.items():
        over = ", ".join(f"{k}={json.dumps(v)}" for k, v in entry["overrides"].items()) or "—"
        cells = [name, over, f"{entry['completed']}/{entry['runs']}"]
        for m in study["metrics"]:
            s = entry["metrics"][m]
            cells.append("—" if s["mean"] is None else f"{fmt(s['mean'])} ± {fmt(s['sd'])}")
            if study["reference"]:
                d = s.get("relative_to_reference")
                cells.append("—" if d is None else f"{d * 100:+.1f} %")
        lines.append("| " + " | ".join(cells) + " |")
    with open(os.path.join(out, "summary.md"), "w") as f:
        f.write("\n".join(lines) + "\n")
    plot(study, out, cases, rows)
    return failed


def plot(study, out, cases, rows):
    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        print("study: matplotlib not found (apt-get install python3-matplotlib): no plot", file=sys.stderr)
        return
    names = list(cases)
    fig, axes = plt.subplots(1, len(study["metrics"]), figsize=(4 * len(study["metrics"]), 3.4), squeeze=False)
    for ax, m in zip(axes[0], study["metrics"]):
        for i, name in enumerate(names):
            s = cases[name]["metrics"][m]
            points = [r[m] for r in rows if r["case"] == name and r[m] is not None]
            ax.plot([i] * len(points), points, "o", color="0.6", markersize=4)
            if s["mean"] is not None:
                ax.errorbar([i], [s["mean"]], yerr=[s["sd"]], fmt="s", color="C0", capsize=4)
        ax.set_xticks(range(len(names)))
        ax.set_xticklabels(names, rotation=20)
        ax.set_title(m, fontsize=10)
        ax.grid(alpha=0.3)
    fig.suptitle(f"study {study['name']}: mean ± SD (squares), seeds (dots)", fontsize=10)
    fig.tight_layout()
    fig.savefig(os.path.join(out, "summary.png"), dpi=110)
    plt.close(fig)


def main():
    parser = argparse.ArgumentParser(description="run a study of angio-run configs over cases and seeds")
    parser.add_argument("study", help="study file (YAML)")
    parser.add_argument("--out", help="study directory (default runs/studies/NAME)")
    here = os.path.dirname(os.path.abspath(__file__))
    parser.add_argument("--angio-run", default=os.path.join(here, "..", "build", "bin", "angio-run"),
                        help="the angio-run executable (default build/bin/angio-run)")
    parser.add_argument("--dry-run", action="store_true", help="print the commands and stop")
    args = parser.parse_args()
    try:
        study = load_study(args.study)
        out = os.path.abspath(args.out or os.path.join("runs", "studies", study["name"]))
        if not args.dry_run and not os.access(args.angio_run, os.X_OK):
            raise StudyError(f"{args.angio_run}: not an executable (build first: tools/setup.sh)")
        if not args.dry_run:
            check_cases(study, os.path.abspath(args.angio_run))
            os.makedirs(out, exist_ok=True)
        rows = run_all(study, out, os.path.abspath(args.angio_run), args.dry_run)
        if args.dry_run:
            return 0
        failed = write_outputs(study, out, rows, aggregate(study, rows))
        print(f"study {study['name']}: {out}/summary.md" + (f" — INCOMPLETE, {len(failed)} runs failed" if failed else ""))
        return 1 if failed else 0
    except StudyError as e:
        print(f"study: {e}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
