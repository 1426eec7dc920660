#!/usr/bin/python3
"""ParaView itself (Debian's `paraview` + `python3-paraview`, through pvbatch under a virtual X
display) reads a run's mesh.pvd and vessels.pvd and draws the full gel with
tools/full_gel_figure.py: the reader finds every frame, ends at the run's end time, lists the
arrays docs/orchestrator.md promises; the mirrored gel has 8× the cells and the vessels 8× the
segments of the 1/8 model, its bounds are the box doubled across the three max faces, and the
PNG has the requested size and shows a gel (not a blank view). Skipped with the reason where
pvbatch, xvfb-run or the ParaView Python module is missing (tools/paraview_check.sh installs them
and runs this test).

  paraview_figure_test.py angio_run=BUILD/bin/angio-run configs=configs figure=tools/full_gel_figure.py"""
import importlib.util
import json
import os
import shutil
import subprocess
import sys
import tempfile
import unittest

import matplotlib.image

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from vtk_reader_test import MESH_CELL, MESH_POINT, VESSEL_CELL, run_small  # noqa: E402  the promised arrays

ARGS = {}
# pvbatch runs Debian's python3 with python3-paraview's module, which conflicts with python3-vtk9
# (the default suite's reader): a machine set up by tools/setup.sh has pvbatch but not the module.
MISSING = [tool for tool in ("pvbatch", "xvfb-run") if shutil.which(tool) is None]
if importlib.util.find_spec("paraview") is None:
    MISSING.append("python3-paraview")


@unittest.skipIf(MISSING, f"{' and '.join(MISSING)} not installed (tools/paraview_check.sh installs "
                          "paraview, python3-paraview and xvfb for its run; python3-paraview and python3-vtk9 "
                          "exclude each other in Debian 12)")
class ParaViewDrawsTheFullGel(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.dir = tempfile.mkdtemp(prefix="angio-paraview-")
        cls.run_dir = os.path.join(cls.dir, "run")
        cls.summary = run_small(ARGS["angio_run"], ARGS["configs"], cls.run_dir)
        with open(os.path.join(cls.run_dir, "config.yaml")) as f:
            import yaml
            cls.size = yaml.safe_load(f)["domain"]["size"]
        cls.png = os.path.join(cls.dir, "gel.png")
        # 24-bit screen: xvfb-run's default 8-bit one has no OpenGL visual for ParaView.
        out = subprocess.run(["xvfb-run", "-a", "-s", "-screen 0 1280x1024x24", "pvbatch", ARGS["figure"],
                              cls.run_dir, "--out", cls.png, "--size", "900x500"],
                             capture_output=True, text=True, timeout=600)
        lines = [l for l in out.stdout.splitlines() if l.startswith("{")]
        if out.returncode != 0 or not lines:
            raise AssertionError(f"pvbatch failed ({out.returncode}):\n{out.stdout[-2000:]}\n{out.stderr[-3000:]}")
        cls.report = json.loads(lines[-1])

    @classmethod
    def tearDownClass(cls):
        shutil.rmtree(cls.dir)

    def test_the_reader_finds_the_frames_and_the_arrays(self):
        r = self.report
        self.assertEqual(r["frames"], self.summary["frames"])
        self.assertAlmostEqual(r["time"], self.summary["end_time"], places=9)
        self.assertLessEqual(set(MESH_POINT), set(r["mesh"]["point"]))
        self.assertLessEqual(set(MESH_CELL), set(r["mesh"]["cell"]))
        self.assertLessEqual(set(VESSEL_CELL), set(r["vessels"]["cell"]))

    def test_the_mirrored_gel_is_the_whole_box(self):
        r = self.report
        self.assertEqual(r["mirror_faces"], ["x_max", "y_max", "z_max"])
        self.assertEqual(r["full_gel"]["cells"], 8 * r["mesh"]["cells"])
        self.assertEqual(r["full_gel"]["vessel_cells"], 8 * r["vessels"]["cells"])
        b = r["full_gel"]["bounds"]
        for axis in range(3):
            lo, hi = b[2 * axis], b[2 * axis + 1]
            # Mirrored across the max face: symmetric about it, whatever the displacement.
            self.assertAlmostEqual(lo + hi, 2 * self.size[axis], delta=1e-6 * self.size[axis], msg=f"axis {axis}")
            self.assertLessEqual(lo, 0.05 * self.size[axis])

    def test_the_png_shows_a_gel(self):
        image = matplotlib.image.imread(self.png)
        self.assertEqual(image.shape[:2], (500, 900))
        ink = (image[..., :3].min(axis=2) < 0.9).mean()  # share of non-white pixels
        self.assertGreater(ink, 0.05)
        self.assertLess(ink, 0.95)


if __name__ == "__main__":
    import key_value_main
    key_value_main.run(ARGS)
