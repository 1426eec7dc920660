#!/usr/bin/python3
"""x <-> y symmetry of the square gel through angio-run, growth alone and coupled (finite-strain
mechanics), five seeds each with its mirror image (growth.mirror_realisation_xy), to day END:

  - path by path: seed 1's coupled run and its mirror image have mirror-image displacement
    fields at the first two steps (u_x of A at a node = u_y of B at the mirror node), to 1e-9
    of the largest displacement (5e-14, 5e-12; at step 3 a rounding tie in the far-field σ_A's
    sprout index parts them by that approximation's error, 5e-6; with the exact σ_A sum they stay
    within 2e-11 through step 4): assembly, solver, σ_A and the default fibre rule (640 points,
    the icosahedral rule joined with its mirror image) treat x and y alike. The control: with the
    320-point icosahedral rule alone (no x = y mirror plane) the same pair differs by that rule's
    quadrature error (3.3e-4 at step 1), which the check must see (> 1e-5);
  - by distribution: the mirror pairs' x - y share per 10° bin shows no detectable and only a
    bounded bias in every bin (tools/symmetry_report.py's criterion), and the pairing removes most
    of the single realisations' variance (the realisation's own lean, which a few independent seeds show).
The day-6 study with the same statistic is configs/studies/square_gel_symmetry.yaml.

  square_gel_symmetry_test.py angio_run=BUILD/bin/angio-run configs=configs tools=tools [end=3.0] [fibre_points=N]
fibre_points runs the 20 main runs with another fibre rule (320: the icosahedral rule alone, whose
pairs then show its asymmetry; docs/mechanics.md, "Fibre rule")."""
import concurrent.futures
import os
import shutil
import subprocess
import sys
import tempfile
import unittest

import numpy as np

try:
    import vtkmodules.vtkIOXML  # noqa: F401  (symmetry_report reads the frames with it)
    HAVE_VTK = True
except ImportError:
    HAVE_VTK = False

ARGS = {}
SEEDS = range(1, 6)


@unittest.skipIf(not HAVE_VTK, "python3-vtk9 is not installed (apt-get install python3-vtk9)")
class SquareGelSymmetry(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        sys.path.insert(0, ARGS["tools"])
        import symmetry_report
        cls.report = symmetry_report
        cls.dir = tempfile.mkdtemp(prefix="angio-symmetry-")
        end = ARGS.get("end", "3.0")
        jobs = []
        for mech in ("none", "finite_strain"):
            for mirror in ("false", "true"):
                for seed in SEEDS:
                    out = os.path.join(cls.dir, "runs", f"mechanics={mech},mirror={mirror}", f"seed{seed}")
                    jobs.append([ARGS["angio_run"], os.path.join(ARGS["configs"], "square_gel.yaml"), "-q",
                                 "--set", f"run.output_dir={out}", "--set", f"run.seed={seed}",
                                 "--set", f"run.end_time={end}", "--set", "run.output_interval=1",
                                 "--set", f"mechanics.backend={mech}", "--set", f"growth.mirror_realisation_xy={mirror}"]
                                + (["--set", "mechanics.backend_properties.threads=1"] if mech != "none" else [])
                                + (["--set", f"mechanics.fibres.quadrature_points={ARGS['fibre_points']}"]
                                   if "fibre_points" in ARGS and mech != "none" else []))
        for mirror in ("false", "true"):  # the control: seed 1 with the icosahedral rule alone, 3 steps
            out = os.path.join(cls.dir, "icosahedral_rule", f"mirror={mirror}")
            jobs.append([ARGS["angio_run"], os.path.join(ARGS["configs"], "square_gel.yaml"), "-q",
                         "--set", f"run.output_dir={out}", "--set", "run.seed=1", "--set", "run.end_time=1.8",
                         "--set", "run.output_interval=1", "--set", f"growth.mirror_realisation_xy={mirror}",
                         "--set", "mechanics.fibres.quadrature_points=320", "--set", "mechanics.backend_properties.threads=1"])
        with concurrent.futures.ThreadPoolExecutor(2) as pool:
            results = list(pool.map(lambda cmd: subprocess.run(cmd, capture_output=True, text=True), jobs))
        for cmd, r in zip(jobs, results):
            if r.returncode != 0:
                raise RuntimeError(f"{' '.join(cmd)} failed ({r.returncode}): {r.stderr[-2000:]}")

    @classmethod
    def tearDownClass(cls):
        shutil.rmtree(cls.dir)

    def run_dir(self, mech, mirror, seed):
        return os.path.join(self.dir, "runs", f"mechanics={mech},mirror={mirror}", f"seed{seed}")

    def test_coupled_mirror_image_solves_are_mirror_images(self):
        ico = os.path.join(self.dir, "icosahedral_rule")
        for step in (1, 2):
            default = self.report.mirror_difference(self.run_dir("finite_strain", "false", 1),
                                             self.run_dir("finite_strain", "true", 1), step)
            control = self.report.mirror_difference(os.path.join(ico, "mirror=false"), os.path.join(ico, "mirror=true"), step)
            print(f"step {step}: |u_A - mirror(u_B)| / max|u| = {default:.1e} (default 640-point rule), "
                  f"{control:.1e} (320-point icosahedral rule)")
            self.assertLess(default, 1e-9, f"step {step}, default fibre rule")
            self.assertGreater(control, 1e-5, f"step {step}: the check no longer sees the icosahedral rule's asymmetry")

    def check_pairs(self, mech):
        seeds, single, pair, _, _ = self.report.analyse(self.dir, mech)
        self.assertEqual(seeds, list(SEEDS))
        m1, _, se1, _ = self.report.stats(single)
        m2, h2, se2, t2 = self.report.stats(pair)
        print(f"{mech}: single x - y {np.round(m1, 4)} (SE {np.round(se1, 4)})")
        print(f"{mech}: pairs  x - y {np.round(m2, 4)} (SE {np.round(se2, 4)}), max |t| {np.abs(t2).max():.1f}")
        self.assertTrue(self.report.pairs_pass(m2, h2, t2, len(seeds)),
                        f"mirror pairs: |t| per bin {np.round(t2, 1)}, |mean| + 95 % {np.round(np.abs(m2) + h2, 4)}")
        removed = 1 - (se2 ** 2).sum() / (se1 ** 2).sum()
        self.assertGreater(removed, 0.9, "the mirror image did not cancel the realisation")

    def test_growth_alone_pairs_cancel(self):
        self.check_pairs("none")

    def test_coupled_pairs_cancel(self):
        self.check_pairs("finite_strain")


if __name__ == "__main__":
    import key_value_main
    key_value_main.run(ARGS)
