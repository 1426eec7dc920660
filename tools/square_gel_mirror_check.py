#!/usr/bin/python3
"""Path-by-path x <-> y checks of the coupled square gel (configs/square_gel.yaml, seed 1), the
figures of docs/mechanics.md ("Fibre rule") and docs/validation.md ("x ↔ y symmetry"):

  1. a run and its mirror image (growth.mirror_realisation_xy), max |u_A − mirror(u_B)| / max |u_A|
     at steps 1-4, for the default settings, the 320-point icosahedral fibre rule, the fibres off,
     and the exact σ_A sum;
  2. each fibre rule's error at the first solve against a 3,200-point Gauss product rule
     (max |Δu| / max |u|; the first step's network does not depend on the mechanics).

  tools/square_gel_mirror_check.py [--angio-run build/bin/angio-run] [--keep DIR]
About 2 minutes on 2 cores (23 short runs, two at a time). Needs python3-vtk9."""
import argparse
import concurrent.futures
import os
import shutil
import subprocess
import sys
import tempfile

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import symmetry_report  # noqa: E402  (the frame readers)

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
VARIANTS = {  # name: --set overrides
    "default (640-point mirrored rule)": [],
    "320-point icosahedral rule": ["mechanics.fibres.quadrature_points=320"],
    "fibres off": ["mechanics.fibres.modulus=0"],
    "exact σ_A sum": ["mechanics.backend_properties.active_stress_exact_sum=true",
                      "mechanics.backend_properties.active_stress_tolerance=0"],
}
RULES = [320, 288, 392, 360, 640, 1280]
REFERENCE_RULE = 3200  # Gauss product, m = 40


def command(angio_run, out, end_time, sets):
    cmd = [angio_run, os.path.join(ROOT, "configs", "square_gel.yaml"), "-q", "--set", f"run.output_dir={out}",
           "--set", "run.seed=1", "--set", f"run.end_time={end_time}", "--set", "run.output_interval=1",
           "--set", "mechanics.backend_properties.threads=1"]
    for s in sets:
        cmd += ["--set", s]
    return cmd


def run_all(commands):
    with concurrent.futures.ThreadPoolExecutor(2) as pool:
        for cmd, done in zip(commands, pool.map(lambda c: subprocess.run(c, capture_output=True, text=True), commands)):
            if done.returncode != 0:
                sys.exit(f"square_gel_mirror_check: {' '.join(cmd)} failed: {done.stderr[-1000:]}")


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--angio-run", default=os.path.join(ROOT, "build", "bin", "angio-run"))
    ap.add_argument("--keep", help="write the runs here and keep them (default: a temporary folder)")
    args = ap.parse_args()
    work = args.keep or tempfile.mkdtemp(prefix="angio-mirror-")
    jobs = []
    for v, (name, sets) in enumerate(VARIANTS.items()):
        for mirror in ("false", "true"):
            jobs.append(command(args.angio_run, f"{work}/pair{v}_{mirror}", 1.8,
                                sets + [f"growth.mirror_realisation_xy={mirror}"]))
    for points in RULES + [REFERENCE_RULE]:
        jobs.append(command(args.angio_run, f"{work}/rule{points}", 0.6, [f"mechanics.fibres.quadrature_points={points}"]))
    run_all(jobs)

    print("1. a run and its mirror image: max |u_A - mirror(u_B)| / max |u_A| at steps 1-4")
    for v, name in enumerate(VARIANTS):
        d = [symmetry_report.mirror_difference(f"{work}/pair{v}_false", f"{work}/pair{v}_true", s) for s in (1, 2, 3, 4)]
        print(f"   {name:36s} " + "  ".join(f"{x:.1e}" for x in d))
    print(f"2. first-solve error of each fibre rule against the {REFERENCE_RULE}-point product rule")
    frame = os.path.join("frames", "mesh_0001.vtu")
    ref = symmetry_report.displacement(os.path.join(work, f"rule{REFERENCE_RULE}", frame))
    for points in RULES:
        u = symmetry_report.displacement(os.path.join(work, f"rule{points}", frame))
        print(f"   {points:5d} points  {np.abs(u - ref).max() / np.abs(ref).max():.1e}")
    if not args.keep:
        shutil.rmtree(work)


if __name__ == "__main__":
    main()
