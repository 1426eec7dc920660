#!/usr/bin/python3
"""Calibrate one parameter the paper's way, then predict other scenes with it.

  tools/calibrate.py CALIBRATION.yaml [-j N] [--out DIR] [--slurm ...study.py options]

The paper set the sprout-stress magnitude `a` by matching the LAC gel's day-6 contraction to the
experiments, then predicted UNC and SAC with that value. This command does the same over a band
of seeds: it looks for the parameter value at which the seed mean of the target metric equals the
target, by a secant iteration in log–log coordinates (the contraction responds to `a` roughly as
a power law, so the secant is close to exact there), and stops when the remaining miss is inside
the seed standard error of the latest mean — a smaller step could not be told apart from seed
noise. Every iterate is one case of a single study run by tools/study.py (Snakemake, `-j N`
locally or `--slurm`), so iterates share the study's run reuse, resume and disk settings, and the
seeds are paired across iterates.

The calibration file (paths relative to it):

  base: ../lac.yaml
  seeds: {first: 1, count: 5}
  set: {mechanics.viscoelastic.time_scheme: physical, mechanics.backend_properties.threads: 1}
  parameter: mechanics.active_stress.magnitude
  target: {metric: probes.eyy, value: 0.36}
  start: [3.72e-12, 1.116e-11]      # the first two iterates
  max_iterations: 8
  report: [probes.eyy, probes.ezz, probes.exx]
  predict: {UNC: ../unc.yaml, SAC: ../sac.yaml}    # scenes run with the calibrated value
  keep: summary
  resources: {runtime: 60, mem_mb: 2000, threads: 1}

Writes OUT/calibration.md and .json (every iterate, the calibrated value with its interval, the
report metrics and ε_zz/ε_yy with 95 % intervals, the predictions with their alignment
histograms), OUT/calibrated.yaml (the resolved base config at the calibrated value: a config a
user can run), and OUT/predictions.png. Exit 1 when it does not converge within max_iterations
or a run fails (the report then says so and no calibrated config is written).
"""
import argparse
import csv
import json
import math
import os
import subprocess
import sys

import yaml

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)

from angio_study import analysis  # noqa: E402
from angio_study.spec import StudyError, located, mapping, overrides, plain, read_seeds  # noqa: E402

KEYS = {"base", "seeds", "set", "parameter", "target", "start", "max_iterations", "report", "predict",
        "keep", "resources"}
STUDY_PY = os.path.join(HERE, "study.py")
ANGIO_RUN = os.path.join(HERE, "..", "build", "bin", "angio-run")   # --angio-run replaces it


def load_calibration(path):
    try:
        with open(path) as f:
            root = yaml.compose(f, Loader=yaml.SafeLoader)
    except (OSError, yaml.YAMLError) as e:
        raise StudyError(f"{path}: {e}")
    top = mapping(root, path, "the calibration", KEYS)
    for key in ("base", "seeds", "parameter", "target", "start"):
        if key not in top:
            raise located(root, path, f"missing '{key}'")
    here = os.path.dirname(os.path.abspath(path))
    target = mapping(top["target"], path, "target", {"metric", "value"})
    start = plain(top["start"])
    if not (isinstance(start, list) and len(start) == 2 and all(isinstance(v, (int, float)) and v > 0 for v in start)
            and start[0] != start[1]):
        raise located(top["start"], path, "start must be two different positive values")
    predict = {name: os.path.normpath(os.path.join(here, p))
               for name, p in overrides(top.get("predict"), path, "predict").items()}
    for name, p in predict.items():
        if not os.path.isfile(p):
            raise located(top["predict"], path, f"predict: {name}: {p} does not exist")
    cal = {
        "path": os.path.abspath(path),
        "name": os.path.splitext(os.path.basename(path))[0],
        "base": os.path.normpath(os.path.join(here, plain(top["base"]))),
        "seeds": read_seeds(top["seeds"], path),
        "common": overrides(top.get("set"), path, "set"),
        "parameter": plain(top["parameter"]),
        "metric": plain(target["metric"]),
        "target": float(plain(target["value"])),
        "start": [float(v) for v in start],
        "max_iterations": int(plain(top["max_iterations"])) if "max_iterations" in top else 8,
        "report": plain(top["report"]) if "report" in top else [plain(target["metric"])],
        "predict": predict,
        "keep": plain(top["keep"]) if "keep" in top else "summary",
        "resources": plain(top["resources"]) if "resources" in top else {},
    }
    if cal["metric"] not in cal["report"]:
        cal["report"].insert(0, cal["metric"])
    if len(cal["seeds"]) < 2:
        raise located(top["seeds"], path, "a calibration needs at least 2 seeds (a standard error)")
    return cal


def case_name(value):
    return f"p={value:.6g}"


def write_study(cal, base, values, out, name):
    """The study file of the iterates so far: one case per value, paired seeds."""
    study = {"base": base, "seeds": cal["seeds"], "metrics": cal["report"], "set": cal["common"],
             "keep": cal["keep"], "cases": [{"name": case_name(v), "set": {cal["parameter"]: v}} for v in values]}
    if cal["resources"]:
        study["resources"] = cal["resources"]
    os.makedirs(out, exist_ok=True)
    path = os.path.join(out, f"{name}.yaml")
    with open(path, "w") as f:
        f.write(f"# written by tools/calibrate.py from {cal['path']}\n")
        yaml.safe_dump(study, f, sort_keys=False)
    return path


def run_study(study_file, out, passthrough):
    command = [sys.executable, STUDY_PY, study_file, "--out", out, "--angio-run", ANGIO_RUN] + passthrough
    print("calibrate: " + " ".join(command), file=sys.stderr, flush=True)
    status = subprocess.run(command).returncode
    with open(os.path.join(out, "summary.json")) as f:
        summary = json.load(f)
    if status != 0 or not summary.get("complete"):
        raise RuntimeError(f"study {study_file} did not complete (exit {status}): "
                           f"{', '.join(summary.get('failed_runs', [])) or 'see its summary.md'}")
    return summary


def per_seed(out, case, metric):
    """The metric of every seed of one case, from the study's results.csv."""
    with open(os.path.join(out, "results.csv")) as f:
        rows = [r for r in csv.DictReader(f) if r["case"] == case]
    return {int(r["seed"]): float(r[metric]) for r in rows if r["status"] == "completed" and r[metric]}


def next_value(history, target):
    """Secant step in log(value) against log(metric) through the last two iterates."""
    (v0, m0), (v1, m1) = history[-2], history[-1]
    if m0 <= 0 or m1 <= 0 or m0 == m1:
        raise RuntimeError(f"the metric does not respond monotonically ({m0} at {v0}, {m1} at {v1})")
    slope = (math.log(m1) - math.log(m0)) / (math.log(v1) - math.log(v0))
    if slope <= 0:
        raise RuntimeError(f"the metric falls as the parameter rises (log-log slope {slope:.3g}); no secant step")
    return math.exp(math.log(v1) + (math.log(target) - math.log(m1)) / slope), slope


def calibrate(cal, out, passthrough):
    values, iterates = list(cal["start"]), []
    study_out = os.path.join(out, "iterates")
    while True:
        study_file = write_study(cal, cal["base"], values, out, "iterates")
        run_study(study_file, study_out, passthrough)
        iterates = []
        for v in values:
            seeds = per_seed(study_out, case_name(v), cal["metric"])
            iterates.append({"value": v, **analysis.band(list(seeds.values()))})
        history = [(it["value"], it["mean"]) for it in iterates]
        last = iterates[-1]
        converged = len(iterates) >= 2 and abs(last["mean"] - cal["target"]) < last["se"]
        if converged or len(values) >= cal["max_iterations"]:
            return iterates, converged, study_out
        proposal, slope = next_value(history, cal["target"])
        last["slope_loglog"] = slope
        values.append(float(f"{proposal:.6g}"))


def report_case(out, case, metrics):
    seeds = {m: per_seed(out, case, m) for m in metrics}
    rows = {m: analysis.band(list(v.values())) for m, v in seeds.items() if v}
    if "probes.eyy" in seeds and "probes.ezz" in seeds:
        pairs = [seeds["probes.ezz"][s] / seeds["probes.eyy"][s] for s in seeds["probes.eyy"]
                 if s in seeds["probes.ezz"] and seeds["probes.eyy"][s]]
        if pairs:  # SAC clamps y: ε_yy = 0, no ratio
            rows["ezz/eyy"] = analysis.band(pairs)
    return rows


def alignment(out, case):
    """Mean and SD per bin of the imaged-region alignment histogram over the seeds."""
    runs = os.path.join(out, "runs", case)
    hists, width = [], None
    for name in sorted(os.listdir(runs)):
        summary = os.path.join(runs, name, "summary.json")
        if os.path.isdir(os.path.join(runs, name)) and os.path.exists(summary):
            with open(summary) as f:
                h = json.load(f).get("alignment_histogram", {})
            if h.get("fractions"):
                hists.append(h["fractions"])
                width = h["bin_width_deg"]
    if not hists:
        return None
    bins = list(zip(*hists))
    return {"bin_width_deg": width, "n": len(hists),
            "mean": [sum(b) / len(b) for b in bins],
            "sd": [analysis.mean_sd(list(b))[1] for b in bins]}


def resolved_config(base, parameter, value, common):
    command = [ANGIO_RUN, base, "--dry-run"]
    for key, v in {**common, parameter: value}.items():
        command += ["--set", f"{key}={json.dumps(v) if isinstance(v, list) else v}"]
    done = subprocess.run(command, capture_output=True, text=True)
    if done.returncode != 0:
        raise RuntimeError(f"angio-run --dry-run failed: {done.stderr.strip()}")
    return done.stdout


def fmt_band(b):
    if b is None or b["n"] == 0:
        return "—"
    ci = b["ci95"]
    if ci is None:  # one seed: no spread to state
        return f"{analysis.fmt(b['mean'])} (n = {b['n']})"
    return f"{analysis.fmt(b['mean'])} ± {analysis.fmt(b['sd'])} [{analysis.fmt(ci[0])}, {analysis.fmt(ci[1])}]"


def write_report(cal, out, iterates, converged, scenes):
    lines = [f"# Calibration {cal['name']}", "",
             f"Parameter `{cal['parameter']}`, target {cal['metric']} = {cal['target']} as the mean over seeds "
             f"{cal['seeds']}; secant in log–log, stop when |mean − target| < SE of the mean.", "",
             "| iterate | value | mean | SD | SE | miss |", "|---|---|---|---|---|---|"]
    for k, it in enumerate(iterates):
        f = analysis.fmt
        lines.append(f"| {k} | {it['value']:.6g} | {f(it['mean'])} | {f(it['sd'])} | {f(it['se'])} | "
                     f"{f(it['mean'] - cal['target'])} |")
    lines += ["", "**Converged**" if converged else f"**NOT converged** in {cal['max_iterations']} iterates", ""]
    if converged and len(iterates) >= 2:
        last, prev = iterates[-1], iterates[-2]
        slope = (last["mean"] - prev["mean"]) / (last["value"] - prev["value"])
        half = analysis.student_t_quantile(0.975, last["n"] - 1) * last["se"] / abs(slope)
        lines += [f"Calibrated value: {last['value']:.4g} (95 % interval from the seed SE through the local slope: "
                  f"± {half:.2g})", ""]
    lines += ["| scene | " + " | ".join(list(cal["report"]) + ["ezz/eyy"]) + " |",
              "|---|" + "---|" * (len(cal["report"]) + 1)]
    for scene, rows in scenes.items():
        lines.append(f"| {scene} | " + " | ".join(fmt_band(rows["metrics"].get(m))
                                                   for m in list(cal["report"]) + ["ezz/eyy"]) + " |")
    lines += ["", "Cells: mean ± SD [95 % t-interval of the mean] over the seeds.", ""]
    for scene, rows in scenes.items():
        h = rows["alignment"]
        if h:
            cells = ", ".join(f"{m:.3f}±{s:.3f}" for m, s in zip(h["mean"], h["sd"]))
            lines.append(f"Alignment {scene} ({h['bin_width_deg']}° bins from 0°, n = {h['n']}): {cells}")
    with open(os.path.join(out, "calibration.md"), "w") as f:
        f.write("\n".join(lines) + "\n")
    with open(os.path.join(out, "calibration.json"), "w") as f:
        json.dump({"calibration": cal, "iterates": iterates, "converged": converged, "scenes": scenes}, f,
                  indent=2, default=str)
    print("\n".join(lines))


def plot_predictions(out, scenes):
    pyplot = analysis.pyplot()
    if pyplot is None:
        return
    fig, (ax1, ax2) = pyplot.subplots(1, 2, figsize=(11, 4))
    names = list(scenes)
    for k, axis in enumerate(("probes.exx", "probes.eyy", "probes.ezz")):
        means = [scenes[s]["metrics"].get(axis, {}).get("mean", float("nan")) for s in names]
        errs = [(lambda b: (b["ci95"][1] - b["mean"]) if b else 0)(scenes[s]["metrics"].get(axis)) for s in names]
        ax1.bar([i + 0.27 * (k - 1) for i in range(len(names))], means, 0.27, yerr=errs, capsize=3,
                label=axis.split(".")[1])
    ax1.set_xticks(range(len(names)), names)
    ax1.set_ylabel("day-6 contraction (mean, 95 % interval)")
    ax1.legend()
    for s in names:
        h = scenes[s]["alignment"]
        if h:
            centres = [h["bin_width_deg"] * (i + 0.5) for i in range(len(h["mean"]))]
            ax2.errorbar(centres, h["mean"], yerr=h["sd"], marker="o", capsize=3, label=s)
    ax2.set_xlabel("angle to the x axis (deg)")
    ax2.set_ylabel("length fraction in the imaged region (mean ± SD)")
    ax2.legend()
    fig.tight_layout()
    fig.savefig(os.path.join(out, "predictions.png"), dpi=110)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("calibration")
    ap.add_argument("--out", help="output folder (default runs/calibrations/NAME)")
    ap.add_argument("--angio-run", help="the angio-run executable (default build/bin/angio-run)")
    args, passthrough = ap.parse_known_args()
    global ANGIO_RUN
    ANGIO_RUN = os.path.abspath(args.angio_run) if args.angio_run else ANGIO_RUN
    try:
        cal = load_calibration(args.calibration)
    except StudyError as e:
        sys.exit(f"calibrate: {e}")
    out = os.path.abspath(args.out or os.path.join("runs", "calibrations", cal["name"]))
    try:
        iterates, converged, lac_out = calibrate(cal, out, passthrough)
        value = iterates[-1]["value"]
        scenes = {"LAC (calibrated)": {"metrics": report_case(lac_out, case_name(value), cal["report"]),
                                       "alignment": alignment(lac_out, case_name(value))}}
        if converged:
            for name, base in cal["predict"].items():
                scene_out = os.path.join(out, "predictions", name)
                run_study(write_study(cal, base, [value], out, f"predict_{name}"), scene_out, passthrough)
                scenes[name] = {"metrics": report_case(scene_out, case_name(value), cal["report"]),
                                "alignment": alignment(scene_out, case_name(value))}
            with open(os.path.join(out, "calibrated.yaml"), "w") as f:
                f.write(f"# {cal['parameter']} calibrated by tools/calibrate.py {cal['path']}\n")
                f.write(resolved_config(cal["base"], cal["parameter"], value, cal["common"]))
        write_report(cal, out, iterates, converged, scenes)
        plot_predictions(out, scenes)
    except (RuntimeError, OSError, StudyError) as e:
        sys.exit(f"calibrate: {e}")
    sys.exit(0 if converged else 1)


if __name__ == "__main__":
    main()
