#!/usr/bin/python3
"""tools/calibrate.py: the secant step on an exact power law, the refusals, and one calibration
end to end with the real services on configs/small.yaml (2 seeds, 2 days).

  calibrate_test.py calibrate=... angio_run=... configs=... [TestName]"""
import json
import math
import os
import shutil
import subprocess
import sys
import tempfile
import unittest

ARGS = {}


def tool():
    sys.path.insert(0, os.path.dirname(ARGS["calibrate"]))
    import calibrate
    return calibrate


class SecantStep(unittest.TestCase):
    def test_an_exact_power_law_is_hit_in_one_step(self):
        cal = tool()
        law = lambda a: 0.07 * (a / 1e-12) ** 0.43   # the sub-linear response of the contraction to a
        history = [(3e-12, law(3e-12)), (9e-12, law(9e-12))]
        value, slope = cal.next_value(history, 0.36)
        self.assertAlmostEqual(slope, 0.43, places=12)
        self.assertAlmostEqual(law(value) / 0.36, 1.0, places=12)

    def test_a_parameter_the_metric_does_not_follow_is_refused(self):
        cal = tool()
        with self.assertRaisesRegex(RuntimeError, "does not respond"):
            cal.next_value([(1.0, 0.2), (2.0, 0.2)], 0.36)
        with self.assertRaisesRegex(RuntimeError, "falls as the parameter rises"):
            cal.next_value([(1.0, 0.3), (2.0, 0.2)], 0.36)


class CalibrateSmall(unittest.TestCase):
    def setUp(self):
        self.dir = tempfile.mkdtemp(prefix="angio-calibrate-")

    def tearDown(self):
        shutil.rmtree(self.dir)

    def write(self, text):
        path = os.path.join(self.dir, "cal.yaml")
        with open(path, "w") as f:
            f.write(text)
        return path

    def calibrate(self, path, *extra):
        return subprocess.run(["/usr/bin/python3", ARGS["calibrate"], path, "--out", os.path.join(self.dir, "out"),
                               "--angio-run", ARGS["angio_run"], *extra], capture_output=True, text=True)

    def test_a_bad_file_names_its_line(self):
        path = self.write(f"base: {ARGS['configs']}/small.yaml\nseeds: [1]\nparameter: x.y\n"
                          "target: {metric: probes.eyy, value: 0.1}\nstart: [1, 2]\n")
        done = self.calibrate(path)
        self.assertNotEqual(done.returncode, 0)
        self.assertRegex(done.stderr, r"cal\.yaml:2:\d+: a calibration needs at least 2 seeds")

    def test_end_to_end_hits_the_target_within_the_seed_error(self):
        path = self.write(f"""base: {ARGS['configs']}/small.yaml
seeds: [1, 2]
set: {{run.end_time: 2.0, growth.fragment_count: 200, mechanics.viscoelastic.time_scheme: physical}}
parameter: mechanics.active_stress.magnitude
target: {{metric: probes.eyy, value: 0.002}}
start: [3.72e-12, 1.0e-11]
max_iterations: 5
report: [probes.eyy, probes.ezz]
predict: {{UNC: {ARGS['configs']}/small.yaml}}
keep: summary
""")
        done = self.calibrate(path, "-j", "2")
        self.assertEqual(done.returncode, 0, done.stderr[-3000:])
        out = os.path.join(self.dir, "out")
        with open(os.path.join(out, "calibration.json")) as f:
            result = json.load(f)
        self.assertTrue(result["converged"])
        last = result["iterates"][-1]
        self.assertGreaterEqual(len(result["iterates"]), 3)          # the secant actually stepped
        self.assertLess(abs(last["mean"] - 0.002), last["se"])
        self.assertIn("UNC", result["scenes"])
        # The calibrated config is a config angio-run accepts, with the calibrated value in it.
        config = os.path.join(out, "calibrated.yaml")
        check = subprocess.run([ARGS["angio_run"], config, "--dry-run"], capture_output=True, text=True)
        self.assertEqual(check.returncode, 0, check.stderr)
        import yaml
        resolved = yaml.safe_load(check.stdout)
        self.assertAlmostEqual(float(resolved["mechanics"]["active_stress"]["magnitude"]) / last["value"], 1.0,
                               places=9)


if __name__ == "__main__":
    rest = []
    for a in sys.argv[1:]:
        if "=" in a and not a.startswith("-"):
            k, v = a.split("=", 1)
            ARGS[k] = v
        else:
            rest.append(a)
    unittest.main(argv=[sys.argv[0]] + rest)
