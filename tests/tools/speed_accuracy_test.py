#!/usr/bin/python3
"""tools/speed_accuracy.py on configs/small.yaml's run, against known answers: the reference
replayed against its own recording has zero error, a coarser fibre rule a positive one, the
table and the chart are written, and the front holds the reference.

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
    def test_small_run(self):
        work = tempfile.mkdtemp(prefix="angio-sa-test-")
        self.addCleanup(shutil.rmtree, work)
        run = os.path.join(work, "run")
        subprocess.run([ARGS["angio_run"], os.path.join(ARGS["configs"], "small.yaml"), "-q", "--set",
                        f"run.output_dir={run}"], check=True)
        cases = os.path.join(work, "cases.yaml")
        with open(cases, "w") as f:
            f.write("reference: [backend_properties.threads=1, fibres.quadrature_points=320]\n"
                    "cases:\n  - {name: same, set: [fibres.quadrature_points=320]}\n"
                    "  - {name: rule 80/x, set: [fibres.quadrature_points=80]}\n")
        out = {k: os.path.join(work, "sa." + k) for k in ("md", "png", "json")}
        subprocess.run([sys.executable, ARGS["tool"], run, "--cases", cases, "--markdown", out["md"], "--png", out["png"],
                        "--json", out["json"], "--bin", os.path.dirname(ARGS["angio_run"])], check=True, capture_output=True)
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


if __name__ == "__main__":
    import key_value_main
    key_value_main.run(ARGS)
