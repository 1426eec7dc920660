#!/usr/bin/python3
"""The shipped scenes beyond a box run end to end with both real services, and report their
probes: configs/disc.yaml (a gmsh quarter disc) and configs/anchored_strip.yaml (a gmsh strip held
by two anchor pads), each to day 2. stats.csv has a column per probe value, summary.json the
probes of the last step, equal to stats.csv's last row; a probe point on a symmetry plane has
exactly no normal displacement; the mesh frames hold the file's mesh. And tools/scene_symmetry.py
tells a symmetric set of runs from a biased one (synthetic studies, known answers).

  scenes_test.py angio_run=BUILD/bin/angio-run configs=configs scene_symmetry=tools/scene_symmetry.py"""
import csv
import json
import os
import random
import shutil
import subprocess
import sys
import tempfile
import unittest

ARGS = {}


def run_scene(directory, name, *extra):
    out = os.path.join(directory, name)
    subprocess.run([ARGS["angio_run"], os.path.join(ARGS["configs"], name + ".yaml"), "-q",
                    "--set", "run.end_time=2", "--set", f"run.output_dir={out}", *extra], check=True)
    with open(os.path.join(out, "stats.csv")) as f:
        rows = list(csv.DictReader(f))
    with open(os.path.join(out, "summary.json")) as f:
        summary = json.load(f)
    return out, rows, summary


class ShippedScenes(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.dir = tempfile.mkdtemp(prefix="angio-scenes-")

    @classmethod
    def tearDownClass(cls):
        shutil.rmtree(cls.dir)

    def check_probes(self, rows, summary, scalars, displacements):
        self.assertEqual(summary["status"], "completed")
        last = rows[-1]
        for name in scalars:
            self.assertAlmostEqual(summary["probes"][name], float(last[name]), delta=1e-9 * abs(float(last[name])) + 1e-300)
        for name in displacements:
            for c in ("ux", "uy", "uz"):
                value = float(last[f"{name}_{c}"])
                self.assertAlmostEqual(summary["probes"][name][c], value, delta=1e-9 * abs(value) + 1e-300)
        self.assertNotIn("exx", last)  # not a box: no box contraction
        return last

    def test_disc(self):
        out, rows, summary = run_scene(self.dir, "disc")
        last = self.check_probes(rows, summary, ["radial_x", "radial_y", "thickness"], ["rim_x", "rim_y", "rim"])
        self.assertGreater(float(last["radial_x"]), 0)  # the gel pulls itself in
        self.assertGreater(float(last["thickness"]), 0)
        self.assertEqual(float(last["rim_x_uy"]), 0.0)  # on the symmetry plane y = 0
        self.assertEqual(float(last["rim_y_ux"]), 0.0)
        with open(os.path.join(out, "mesh.pvd")) as f:
            self.assertIn("mesh_", f.read())

    def test_disc_turned(self):
        # The quarter turned by 30°: its cut planes are tilted symmetry planes. A point of the cut
        # plane cut_a (the turned y = 0) moves in that plane: u·n = 0, n = (−sin 30°, cos 30°, 0).
        _, rows, summary = run_scene(self.dir, "disc_turned", "--set",
                                     "probes.edge_a={displacement: [2598.0762113533160, 1500, 1000]}")
        last = self.check_probes(rows, summary, ["radial_a", "radial_b", "thickness"], ["edge_a"])
        self.assertGreater(float(last["radial_a"]), 0)
        u = [float(last[f"edge_a_{c}"]) for c in ("ux", "uy", "uz")]
        self.assertGreater(abs(u[0]) + abs(u[1]), 0.1)
        self.assertLess(abs(-0.5 * u[0] + 0.75 ** 0.5 * u[1]), 1e-9 * (abs(u[0]) + abs(u[1])))

    def test_anchored_strip(self):
        out, rows, summary = run_scene(self.dir, "anchored_strip")
        last = self.check_probes(rows, summary, ["span", "width", "height"], ["left", "right", "left_end", "right_end"])
        self.assertGreater(float(last["height"]), 0)
        self.assertEqual(float(last["left_uy"]), 0.0)
        self.assertGreater(float(last["left_end_ux"]), 0)   # the free ends move towards the middle
        self.assertLess(float(last["right_end_ux"]), 0)


class SymmetryCheck(unittest.TestCase):
    """scene_symmetry.py on studies made up here: d = A − B is noise, or noise plus a bias."""

    def study(self, bias, seeds=12):
        root = tempfile.mkdtemp(prefix="angio-symmetry-")
        self.addCleanup(shutil.rmtree, root)
        rng = random.Random(5)
        for s in range(1, seeds + 1):
            run = os.path.join(root, "runs", "plain", f"seed{s}")
            os.makedirs(run)
            a, b = rng.gauss(1.0, 0.1), rng.gauss(1.0, 0.1)
            with open(os.path.join(run, "stats.csv"), "w") as f:
                f.write("step,time,a,b_ux\n0,0,0,0\n")
                f.write(f"1,1,{a + bias},{-b}\n")
            open(os.path.join(run, "summary.json"), "w").write("{}")
        return root

    def check(self, root, *extra):
        return subprocess.run([sys.executable, ARGS["scene_symmetry"], root, "--pair", "a=-b_ux", *extra],
                              capture_output=True, text=True)

    def test_noise_passes_and_a_bias_fails(self):
        passed = self.check(self.study(0.0))
        self.assertEqual(passed.returncode, 0, passed.stdout + passed.stderr)
        self.assertIn("| a = −b_ux |", passed.stdout)
        failed = self.check(self.study(0.5))
        self.assertEqual(failed.returncode, 1, failed.stdout + failed.stderr)
        self.assertIn("**no**", failed.stdout)

    def test_a_missing_column_is_named(self):
        root = self.study(0.0)
        r = subprocess.run([sys.executable, ARGS["scene_symmetry"], root, "--pair", "a=c"], capture_output=True, text=True)
        self.assertEqual(r.returncode, 2)
        self.assertIn("no column 'c'", r.stderr)


if __name__ == "__main__":
    import key_value_main
    key_value_main.run(ARGS)
