#!/usr/bin/python3
"""tools/study.py against the fake services (closed-form answers): the table's means and SDs
against the per-run summaries, resuming, a failing case reported as INCOMPLETE, and study-file
errors with their line. Run by CTest (tests/tools/CMakeLists.txt) with the paths as arguments."""
import json
import math
import os
import shutil
import subprocess
import sys
import tempfile
import unittest

ARGS = {}


def read(path):
    with open(path) as f:
        return f.read()


def load(path):
    return json.loads(read(path))


def study(path, *extra):
    return subprocess.run(["/usr/bin/python3", ARGS["study"], path, "--angio-run", ARGS["angio_run"], *extra],
                          capture_output=True, text=True)


class StudyDriver(unittest.TestCase):
    def setUp(self):
        self.dir = tempfile.mkdtemp(prefix="angio-study-")

    def tearDown(self):
        shutil.rmtree(self.dir)

    def write_study(self, cases, name="s"):
        fake = ARGS["fake"]
        text = f"""base: {ARGS['configs']}/small.yaml
seeds: [7, 8]
reference: full
metrics: [contraction.exx, counts.active_tips, steps]
set:
  growth.launch.command: ['{fake}', --role, growth]
  mechanics.launch.command: ['{fake}', --role, mechanics]
cases:
{cases}
"""
        path = os.path.join(self.dir, name + ".yaml")
        with open(path, "w") as f:
            f.write(text)
        return path

    def test_table_matches_the_runs_and_a_second_call_reuses_them(self):
        path = self.write_study("  - {name: full}\n  - {name: half, set: {run.end_time: 0.5}}\n")
        out = os.path.join(self.dir, "out")
        r = study(path, "--out", out)
        self.assertEqual(r.returncode, 0, r.stdout + r.stderr)
        summary = load(os.path.join(out, "summary.json"))
        self.assertTrue(summary["complete"])
        for case, end in (("full", 1.0), ("half", 0.5)):
            runs = [load(os.path.join(out, case, f"seed{s}", "summary.json")) for s in (7, 8)]
            m = summary["cases"][case]["metrics"]
            # The fake mechanics contracts by exactly 0.01 t: same for both seeds.
            self.assertAlmostEqual(m["contraction.exx"]["mean"], 0.01 * end, places=12)
            self.assertEqual(m["contraction.exx"]["sd"], 0.0)
            tips = [r["counts"]["active_tips"] for r in runs]
            self.assertNotEqual(tips[0], tips[1])  # the fake growth's count depends on the seed's parity
            mean = sum(tips) / 2
            self.assertAlmostEqual(m["counts.active_tips"]["mean"], mean)
            self.assertAlmostEqual(m["counts.active_tips"]["sd"], math.sqrt(sum((t - mean) ** 2 for t in tips)))
        self.assertAlmostEqual(summary["cases"]["half"]["metrics"]["contraction.exx"]["relative_to_reference"], -0.5)
        table = read(os.path.join(out, "summary.md"))
        self.assertIn("| half |", table)
        self.assertNotIn("INCOMPLETE", table)
        self.assertTrue(os.path.getsize(os.path.join(out, "summary.png")) > 1000)
        self.assertEqual(len(read(os.path.join(out, "results.csv")).splitlines()), 5)
        stamp = os.path.getmtime(os.path.join(out, "full", "seed7", "summary.json"))
        again = study(path, "--out", out)
        self.assertEqual(again.returncode, 0, again.stderr)
        self.assertEqual(again.stdout.count("reused"), 4, again.stdout)
        self.assertEqual(os.path.getmtime(os.path.join(out, "full", "seed7", "summary.json")), stamp)

    def test_a_failing_case_makes_the_study_incomplete(self):
        crash = ARGS["fake"]
        path = self.write_study("  - {name: full}\n  - name: crash\n    set:\n"
                                f"      mechanics.launch.command: ['{crash}', --role, mechanics, --crash-at-step, '1']\n")
        out = os.path.join(self.dir, "out")
        r = study(path, "--out", out)
        self.assertEqual(r.returncode, 1, r.stdout + r.stderr)
        summary = load(os.path.join(out, "summary.json"))
        self.assertFalse(summary["complete"])
        self.assertEqual(sorted(summary["failed_runs"]), ["crash/seed7", "crash/seed8"])
        self.assertIsNone(summary["cases"]["crash"]["metrics"]["contraction.exx"]["mean"])
        self.assertIn("INCOMPLETE: 2 of 4 runs", read(os.path.join(out, "summary.md")))
        # A failed run directory is not silently replaced by a rerun.
        again = study(path, "--out", out)
        self.assertEqual(again.returncode, 2)
        self.assertIn("is not a completed run", again.stderr)

    def test_study_file_errors_name_the_line(self):
        path = self.write_study("  - {name: full}\n  - {name: full}\n")
        r = study(path, "--dry-run")
        self.assertEqual(r.returncode, 2)
        self.assertIn(f"{path}:10:", r.stderr)  # the second case
        self.assertIn("case 'full' appears twice", r.stderr)
        path = self.write_study("  - {name: full, sett: {}}\n", name="t")
        r = study(path, "--dry-run")
        self.assertIn(f"{path}:9:", r.stderr)
        self.assertIn("unknown key 'sett'", r.stderr)
        # An override angio-run rejects stops the study before any run, with angio-run's reason.
        path = self.write_study("  - {name: full}\n  - {name: bad, set: {growth.branch_rate: -1}}\n", name="u")
        out = os.path.join(self.dir, "out-u")
        r = study(path, "--out", out)
        self.assertEqual(r.returncode, 2)
        self.assertIn("case bad: angio-run rejects its config", r.stderr)
        self.assertIn("growth.branch_rate", r.stderr)
        self.assertFalse(os.path.exists(out))


if __name__ == "__main__":
    for arg in sys.argv[1:5]:
        key, value = arg.split("=", 1)
        ARGS[key] = value
    unittest.main(argv=[sys.argv[0]] + sys.argv[5:], verbosity=2)
