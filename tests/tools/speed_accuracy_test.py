#!/usr/bin/python3
"""tools/speed_accuracy.py on configs/small.yaml's run, against known answers: the reference
replayed against its own recording has zero error, a coarser fibre rule a positive one, the
table and the chart are written, and the front holds the reference. The fidelity table it writes
adds the floor (the reference against a finer setting) to every error, bounds the box's
contraction error by the displacement error it comes from, and is what angio-run chooses from.

  speed_accuracy_test.py angio_run=BUILD/bin/angio-run configs=configs tool=tools/speed_accuracy.py"""
import json
import os
import shutil
import subprocess
import sys
import tempfile
import unittest

ARGS = {}


class SpeedAccuracy(unittest.TestCase):
    def small_run(self):
        """A run of configs/small.yaml in a fresh folder: (the folder, the run directory)."""
        work = tempfile.mkdtemp(prefix="angio-sa-test-")
        self.addCleanup(shutil.rmtree, work)
        run = os.path.join(work, "run")
        subprocess.run([ARGS["angio_run"], os.path.join(ARGS["configs"], "small.yaml"), "-q", "--set",
                        f"run.output_dir={run}"], check=True)
        return work, run

    def test_small_run(self):
        work, run = self.small_run()
        cases = os.path.join(work, "cases.yaml")
        with open(cases, "w") as f:
            f.write("reference: [backend_properties.threads=1, fibres.quadrature_points=320]\n"
                    "cases:\n  - {name: same, set: [fibres.quadrature_points=320]}\n"
                    "  - {name: rule 80/x, set: [fibres.quadrature_points=80]}\n"
                    "finer: [fibres.quadrature_points=640]\n")
        out = {k: os.path.join(work, "sa." + k) for k in ("md", "png", "json", "table")}
        subprocess.run([sys.executable, ARGS["tool"], run, "--cases", cases, "--markdown", out["md"], "--png", out["png"],
                        "--json", out["json"], "--fidelity-table", out["table"], "--scene", "SMALL",
                        "--bin", os.path.dirname(ARGS["angio_run"])], check=True, capture_output=True)
        with open(out["json"]) as f:
            result = json.load(f)
        rows = {r["name"]: r for r in result["rows"]}
        self.assertEqual(rows["same"]["error"], 0.0)
        self.assertGreater(rows["rule 80/x"]["error"], 1e-6)
        self.assertGreater(result["max_u_ref"], 0)
        self.assertGreater(rows["reference"]["seconds_per_solve"], 0)
        with open(out["md"]) as f:
            self.assertIn("| rule 80/x |", f.read())
        self.assertGreater(os.path.getsize(out["png"]), 10000)
        self.check_fidelity_table(out["table"], rows, result)

    def check_fidelity_table(self, path, measured, result):
        with open(path) as f:
            table = json.load(f)
        rows = {r["name"]: r for r in table["rows"]}
        floor = table["floor"]
        self.assertEqual(floor["contraction_error"], result["finer"]["contraction_error"])
        self.assertGreater(floor["contraction_error"], 0)  # 320 against 640 points differ
        self.assertEqual(rows["same"]["settings"], ["fibres.quadrature_points=320"])  # the thread count is not a setting
        self.assertAlmostEqual(rows["same"]["contraction_error"], floor["contraction_error"], delta=1e-3 * floor["contraction_error"])
        rough = measured["rule 80/x"]
        self.assertGreater(rough["contraction_error"], 0)
        # A box strain is a difference of two nodes' u over the box's length: its error is at most 2 max |Δu| / L.
        shortest = 1500.0  # configs/small.yaml's smallest box edge, µm
        self.assertLessEqual(rough["contraction_error"], 2 * rough["max_abs"] / shortest)
        self.assertAlmostEqual(rows["rule 80/x"]["contraction_error"], rough["contraction_error"] + floor["contraction_error"],
                               delta=2e-3 * rows["rule 80/x"]["contraction_error"])
        # angio-run chooses from it: a target between the two errors leaves the 320-point rows (the reference and
        # its copy, whichever measured cheaper), one below the floor is refused.
        between = (rows["same"]["contraction_error"] + rows["rule 80/x"]["contraction_error"]) / 2
        base = os.path.join(ARGS["configs"], "small.yaml")
        for target, expected in ((between / 1e6, None), (between, "mechanics.fibres.quadrature_points=320")):
            r = subprocess.run([ARGS["angio_run"], base, "--dry-run", "--set", f"fidelity.contraction_error={target!r}",
                                "--set", f"fidelity.table={path}"], capture_output=True, text=True)
            if expected is None:
                self.assertEqual(r.returncode, 2, r.stderr)
                self.assertIn("fidelity.contraction_error: no setting of", r.stderr)
            else:
                self.assertEqual(r.returncode, 0, r.stderr)
                self.assertIn(expected, r.stderr)
                self.assertNotIn("chose 'rule 80/x'", r.stderr)
        # A run records what it chose and the error predicted for it.
        run = os.path.join(os.path.dirname(path), "chosen")
        subprocess.run([ARGS["angio_run"], base, "-q", "--set", f"run.output_dir={run}", "--set",
                        f"fidelity.contraction_error={between!r}", "--set", f"fidelity.table={path}"], check=True)
        with open(os.path.join(run, "summary.json")) as f:
            record = json.load(f)["fidelity"]
        self.assertIn(record["chosen"], ("reference", "same"))
        self.assertEqual(record["settings"], ["mechanics.fibres.quadrature_points=320"])
        self.assertEqual(record["predicted_error"]["contraction_error"], rows[record["chosen"]]["contraction_error"])
        self.assertEqual(record["target"], {"contraction_error": between})
        self.assertEqual(record["table"]["scene"], "SMALL")


    def test_mesh_cases(self):
        """The mesh as the knob: every setting replays the run's requests on its own mesh
        (angio-trace replay --remesh). The run's own mesh, replayed on itself through the transfer,
        has zero error against a reference on that mesh; a coarser and a nested finer mesh are
        compared at the nodes they share, and the tool refuses to make a fidelity table of them."""
        work, run = self.small_run()
        cases = os.path.join(work, "cases.yaml")
        with open(cases, "w") as f:  # configs/small.yaml's mesh is 4×2×2
            f.write("reference: [backend_properties.threads=1]\nreference_mesh: [8, 4, 4]\ncases:\n"
                    "  - {name: own, mesh: [4, 2, 2]}\n  - {name: coarse, mesh: [2, 1, 1]}\n"
                    "  - {name: same as the reference, mesh: [8, 4, 4]}\n")
        out = os.path.join(work, "mesh.json")
        bin_dir = os.path.dirname(ARGS["angio_run"])
        subprocess.run([sys.executable, ARGS["tool"], run, "--cases", cases, "--json", out, "--bin", bin_dir],
                       check=True, capture_output=True)
        with open(out) as f:
            rows = {r["name"]: r for r in json.load(f)["rows"]}
        self.assertEqual(rows["same as the reference"]["error"], 0.0)  # the transfer and the solve are deterministic
        self.assertEqual(rows["same as the reference"]["shared_nodes"], 9 * 5 * 5)
        self.assertEqual(rows["own"]["shared_nodes"], 5 * 3 * 3)  # every node of the nested coarser mesh
        self.assertEqual(rows["coarse"]["shared_nodes"], 3 * 2 * 2)
        self.assertGreater(rows["own"]["contraction_error"], 0)
        self.assertGreater(rows["coarse"]["contraction_error"], 0)
        refused = subprocess.run([sys.executable, ARGS["tool"], run, "--cases", cases, "--replot", out, "--fidelity-table",
                                  os.path.join(work, "t.json"), "--scene", "SMALL", "--bin", bin_dir],
                                 capture_output=True, text=True)
        self.assertNotEqual(refused.returncode, 0)
        self.assertIn("the cases change the mesh", refused.stderr)


if __name__ == "__main__":
    import key_value_main
    key_value_main.run(ARGS)
