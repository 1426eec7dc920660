#!/usr/bin/python3
"""tools/model_error.py against independent truth: the paired shift and its interval against
scipy.stats' paired t-test, a shift the seeds resolve and one they do not, the alignment bin that
moved, and the refusals (a run that did not finish, a case missing a seed, no reference).

  model_error_test.py tool=tools/model_error.py"""
import json
import os
import subprocess
import sys
import tempfile
import unittest

import scipy.stats

ARGS = {}
SEEDS = [1, 2, 3, 4, 5]
# Seed-to-seed spread shared by every case (common random numbers): what pairing removes.
SPREAD = [0.012, -0.008, 0.003, -0.011, 0.004]
ALIGN = [0.02, 0.06, 0.09, 0.14, 0.11, 0.09, 0.11, 0.17, 0.21]


def write(study, case, seed, eyy, ezz, align=ALIGN, mech=10.0, status="completed"):
    run = os.path.join(study, "runs", case, f"seed{seed}")
    os.makedirs(run)
    with open(os.path.join(run, "summary.json"), "w") as f:
        json.dump({"status": status, "probes": {"eyy": eyy, "ezz": ezz, "exx": 0.0},
                   "alignment_histogram": {"bin_width_deg": 10.0, "fractions": align},
                   "wall_time_s": {"mechanics_compute": mech, "total": mech + 5}}, f)


def d_eyy_cell(table, case):
    """The Δε_yy cell of a case's row of the Markdown table."""
    return table.split(f"| {case} |")[1].split("\n")[0].split("|")[4]


def run_tool(study, *extra):
    out = os.path.join(study, "report.json")
    done = subprocess.run([sys.executable, ARGS["tool"], study, "--json", out, *extra], capture_output=True, text=True)
    if done.returncode != 0:
        return done, None
    with open(out) as f:
        return done, json.load(f)


class ModelError(unittest.TestCase):
    def setUp(self):
        self.tmp = tempfile.TemporaryDirectory()
        self.study = self.tmp.name

    def tearDown(self):
        self.tmp.cleanup()

    def build(self):
        wobble = [1e-4, -2e-4, 1.5e-4, -0.5e-4, 0.0]  # per-seed noise of a setting's shift
        for seed, s, w in zip(SEEDS, SPREAD, wobble):
            write(self.study, "reference", seed, 0.16 + s, 0.15 + s, mech=90.0)
            write(self.study, "biased", seed, 0.16 + s + 0.004 + w, 0.15 + s + w, mech=20.0)
            write(self.study, "noisy", seed, 0.16 + s + 5 * w, 0.15 + s - 5 * w, mech=25.0)
            moved = list(ALIGN)
            moved[8] += 0.01 + w
            moved[0] -= 0.01 + w
            write(self.study, "tilted", seed, 0.16 + s, 0.15 + s, align=moved, mech=30.0)

    def test_paired_shifts_against_scipy(self):
        self.build()
        done, rows = run_tool(self.study)
        self.assertEqual(done.returncode, 0, done.stderr)
        by = {r["name"]: r for r in rows}
        self.assertEqual(rows[0]["name"], "reference")
        ref = [0.16 + s for s in SPREAD]
        biased = [r["probes"]["eyy"] for r in self.summaries("biased")]
        test = scipy.stats.ttest_rel(biased, ref)
        d = by["biased"]["d_eyy"]
        self.assertAlmostEqual(d["mean"], sum(b - a for a, b in zip(ref, biased)) / 5, places=12)
        self.assertAlmostEqual(d["mean"] / d["se"], test.statistic, places=9)
        self.assertAlmostEqual(d["half95"], scipy.stats.t.ppf(0.975, 4) * d["se"], places=9)
        self.assertLess(test.pvalue, 0.05)
        self.assertIn("(resolved)", d_eyy_cell(done.stdout, "biased"))
        noisy = by["noisy"]["d_eyy"]
        self.assertGreater(noisy["ci95"][1], 0)  # the wobble of ±1e-3 around 0: not resolved
        self.assertLess(noisy["ci95"][0], 0)
        self.assertNotIn("(resolved)", d_eyy_cell(done.stdout, "noisy"))
        self.assertIn(by["tilted"]["alignment_bin"], (0, 8))  # the two bins that moved, by ±(0.01 + w)
        self.assertGreater(by["tilted"]["alignment_t"], 10)
        self.assertAlmostEqual(by["biased"]["mechanics_s"], 20.0)
        # total = mechanics + 5 in every run, and each case's mechanics time is the same for every seed
        self.assertAlmostEqual(by["biased"]["d_total_s"]["mean"], by["biased"]["mechanics_s"] - by["reference"]["mechanics_s"])
        self.assertAlmostEqual(by["biased"]["d_total_s"]["half95"], 0.0)

    def test_other_strains(self):
        self.build()
        done, rows = run_tool(self.study, "--strains", "exx,ezz")
        self.assertEqual(done.returncode, 0, done.stderr)
        _, default_rows = run_tool(self.study)
        by, default_by = {r["name"]: r for r in rows}, {r["name"]: r for r in default_rows}
        self.assertEqual(by["biased"]["d_exx"]["mean"], 0.0)  # exx is 0 in every summary
        self.assertEqual(by["biased"]["d_ezz"], default_by["biased"]["d_ezz"])
        self.assertNotIn("d_eyy", by["biased"])
        self.assertIn("| ε_xx | Δε_xx |", done.stdout)
        done, _ = run_tool(self.study, "--strains", "exx")
        self.assertEqual(done.returncode, 2)

    def summaries(self, case):
        out = []
        for s in SEEDS:
            with open(os.path.join(self.study, "runs", case, f"seed{s}", "summary.json")) as f:
                out.append(json.load(f))
        return out

    def test_refusals_name_the_run(self):
        self.build()
        write(self.study, "broken", 1, 0.1, 0.1, status="failed")
        done, _ = run_tool(self.study)
        self.assertEqual(done.returncode, 2)
        self.assertIn("broken/seed1", done.stderr)
        self.assertIn("not completed", done.stderr)

    def test_missing_seed_and_reference(self):
        self.build()
        for s in SEEDS[:3]:
            write(self.study, "short", s, 0.16, 0.15)
        done, _ = run_tool(self.study)
        self.assertEqual(done.returncode, 2)
        self.assertIn("'short' lacks seeds [4, 5]", done.stderr)
        done, _ = run_tool(self.study, "--reference", "nonesuch")
        self.assertEqual(done.returncode, 2)
        self.assertIn("no case 'nonesuch'", done.stderr)


if __name__ == "__main__":
    for a in sys.argv[1:]:
        k, v = a.split("=", 1)
        ARGS[k] = v
    unittest.main(argv=[sys.argv[0]], verbosity=2)
