#!/usr/bin/python3
"""Mechanics cost against mechanics error, path by path: one recorded run's mechanics requests
(its sprouts, φ and ρ of every solve) replayed under each setting against a reference setting.

The coupled model is chaotic, so two settings run as two runs give two realisations; replaying
the same recorded requests removes that: every setting solves exactly the same loads, and the
difference of its displacements from the reference setting's is its error alone.

  1. `angio-trace replay RUN/trace.pb --set <reference> --record REF` against a fresh
     angio-mechanics: the reference setting's replies to the recorded requests (REF, a trace).
  2. For each case, `angio-trace replay REF --set <case> --json`: the case's replies compared with
     the reference's, field by field, and the case's compute seconds (the service's own Timing).
  error = max over all solves and nodes of |u − u_ref| / max |u_ref|; cost = compute seconds per
  solve (one thread: backend_properties.threads = 1 in the reference and so in every case).

  tools/speed_accuracy.py RUN [--cases FILE] [--markdown F] [--png F] [--json F] [--bin BUILD/bin]
RUN is a run directory with a trace.pb (e.g. of `angio-run configs/lac.yaml`). The cases file is
YAML: `reference: [path=value, ...]` and `cases: [{name, set: [path=value, ...]}]`, each case's
settings applied on top of the reference's; default configs/speed_accuracy/lac_mechanics.yaml.
Needs the build's angio-mechanics and angio-trace (build/bin) and python3-yaml."""
import argparse
import json
import os
import subprocess
import sys
import tempfile
import time

import yaml

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from angio_study.analysis import finish_cost_error_chart, pareto  # noqa: E402

HERE = os.path.dirname(os.path.abspath(__file__))
DEFAULT_BIN = os.path.join(HERE, "..", "build", "bin")


def replay(bin_dir, trace, settings, workdir, name, record=None):
    """One replay against a fresh angio-mechanics; its JSON result."""
    stem = "".join(c if c.isalnum() else "_" for c in name)  # a case name may hold "/" or spaces
    sock = os.path.join(workdir, stem + ".sock")
    log = open(os.path.join(workdir, stem + ".log"), "w")
    service = subprocess.Popen([os.path.join(bin_dir, "angio-mechanics"), "--bind", "ipc://" + sock], stdout=log, stderr=log)
    try:
        for _ in range(100):
            if os.path.exists(sock):
                break
            time.sleep(0.05)
        cmd = [os.path.join(bin_dir, "angio-trace"), "replay", trace, "--endpoint", "ipc://" + sock, "--json",
               "--silence-timeout", "120"]
        for s in settings:
            cmd += ["--set", s]
        if record:
            cmd += ["--record", record]
        out = subprocess.run(cmd, capture_output=True, text=True)
        if out.returncode not in (0, 1):  # 1: differs (a case's error), anything else: no answer
            raise RuntimeError(f"{name}: angio-trace replay exit {out.returncode}: {out.stdout[-400:]} {out.stderr[-400:]}")
        result = json.loads(out.stdout.strip().splitlines()[-1])
        if result["failure"]:
            raise RuntimeError(f"{name}: {result['failure']}")
        return result
    finally:
        service.terminate()
        service.wait(timeout=30)
        log.close()


def max_displacement(bin_dir, trace_path):
    sys.path.insert(0, os.path.join(bin_dir, "..", "python"))  # the build's package, with its generated messages_pb2
    from angiocosim import trace
    largest = 0.0
    with trace.open(trace_path) as t:
        for r in t.records():
            e = r.envelope()
            if r.direction == "REPLY" and e.HasField("mechanics_reply"):
                largest = max([largest] + [abs(v) for v in e.mechanics_reply.kinematics.displacement])
    return largest


def plot(rows, png, title):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(figsize=(8, 5.2))
    points = [(r["seconds_per_solve"], max(r["error"], 1e-16)) for r in rows]
    front = pareto(points)
    ax.plot([points[i][0] for i in front], [points[i][1] for i in front], "k--", lw=1, label="non-dominated front")
    for r, (c, e) in zip(rows, points):
        style = dict(marker="*", s=160, c="tab:red") if r["name"] == "default" else dict(marker="o", s=40, c="tab:blue")
        ax.scatter([c], [e], zorder=3, **style)
        ax.annotate(r["name"], (c, e), textcoords="offset points", xytext=(5, 4), fontsize=7)
    finish_cost_error_chart(fig, ax, "mechanics compute seconds per solve (one thread)",
                            "max |u − u_ref| / max |u_ref| over all solves", title, png)


def markdown(rows, reference, run, solves):
    front = set(pareto([(r["seconds_per_solve"], r["error"]) for r in rows]))
    lines = [f"<!-- made by tools/speed_accuracy.py {run} -->", "",
             f"Reference: `{' '.join(reference)}`; {solves} solves replayed per setting.", "",
             "| setting | on top of the reference | compute s per solve | max \\|Δu\\| / max \\|u_ref\\| | max \\|Δu\\| (µm) | on the front |",
             "|---|---|---|---|---|---|"]
    for i, r in enumerate(rows):
        lines.append(f"| {r['name']} | `{' '.join(r['set']) or '—'}` | {r['seconds_per_solve']:.3f} | {r['error']:.2e} | "
                     f"{r['max_abs']:.3g} | {'yes' if i in front else ''} |")
    return "\n".join(lines) + "\n"


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("run")
    ap.add_argument("--cases", default=os.path.join(HERE, "..", "configs", "speed_accuracy", "lac_mechanics.yaml"))
    ap.add_argument("--markdown")
    ap.add_argument("--png")
    ap.add_argument("--json")
    ap.add_argument("--bin", default=DEFAULT_BIN, help="the build's bin folder (angio-mechanics, angio-trace)")
    args = ap.parse_args()
    with open(args.cases) as f:
        spec = yaml.safe_load(f)
    trace = os.path.join(args.run, "trace.pb")
    with tempfile.TemporaryDirectory(prefix="angio-speed-accuracy-") as work:
        ref_trace = os.path.join(work, "reference.pb")
        ref = replay(args.bin, trace, spec["reference"], work, "reference", record=ref_trace)
        solves = ref["requests"] - 1
        scale = max_displacement(args.bin, ref_trace)
        rows = [{"name": "reference", "set": [], "seconds_per_solve": ref["compute_seconds"] / solves, "error": 0.0,
                 "max_abs": 0.0}]
        print(f"reference: {rows[0]['seconds_per_solve']:.3f} s/solve, max |u| {scale:.4g} µm", flush=True)
        for case in spec["cases"]:
            r = replay(args.bin, ref_trace, case["set"], work, case["name"])
            d = r["fields"].get("mechanics_reply.kinematics.displacement", {"max_absolute": 0.0})
            rows.append({"name": case["name"], "set": case["set"], "seconds_per_solve": r["compute_seconds"] / solves,
                         "error": d["max_absolute"] / scale, "max_abs": d["max_absolute"]})
            print(f"{case['name']}: {rows[-1]['seconds_per_solve']:.3f} s/solve, error {rows[-1]['error']:.2e}", flush=True)
    text = markdown(rows, spec["reference"], args.run, solves)
    print(text)
    if args.markdown:
        open(args.markdown, "w").write(text)
    if args.json:
        json.dump({"reference": spec["reference"], "max_u_ref": scale, "solves": solves, "rows": rows}, open(args.json, "w"), indent=1)
    if args.png:
        plot(rows, args.png, f"mechanics cost against error, path by path ({os.path.basename(os.path.normpath(args.run))}, {solves} solves)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
