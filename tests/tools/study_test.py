#!/usr/bin/python3
"""tools/study.py against the fake services, whose answers are closed forms (the fake mechanics
contracts by exactly 0.01 t, so probes.exx = 0.01 end_time for every seed): tables against
the per-run summaries, reuse only of the same run, a changed override rerun, another build
stopped, failures reported as INCOMPLETE, designs expanded from the resolved base config, the
normalised sensitivity, dry-run commands that work in a shell, the disk setting, the folder
lock, and the Student-t quantiles against closed forms. Run by CTest (tests/tools/CMakeLists.txt)
with the paths as arguments."""
import fcntl
import gzip
import json
import math
import os
import shutil
import subprocess
import sys
import tarfile
import tempfile
import unittest

ARGS = {}


def read(path):
    with open(path) as f:
        return f.read()


def load(path):
    return json.loads(read(path))


def study(path, *extra, angio_run=None):
    return subprocess.run(["/usr/bin/python3", ARGS["study"], path, "--angio-run", angio_run or ARGS["angio_run"],
                           "-j", "2", *extra], capture_output=True, text=True)


class StudyDriver(unittest.TestCase):
    def setUp(self):
        self.dir = tempfile.mkdtemp(prefix="angio-study-")
        self.out = os.path.join(self.dir, "out")

    def tearDown(self):
        shutil.rmtree(self.dir)

    def write_study(self, body, name="s", seeds="[7, 8]", extra=""):
        fake = ARGS["fake"]
        text = f"""base: {ARGS['configs']}/small.yaml
seeds: {seeds}
metrics: [probes.exx, counts.active_tips, steps]
set:
  growth.launch.command: ['{fake}', --role, growth]
  mechanics.launch.command: ['{fake}', --role, mechanics]
{extra}{body}
"""
        path = os.path.join(self.dir, name + ".yaml")
        with open(path, "w") as f:
            f.write(text)
        return path

    def run_dir(self, case, seed):
        return os.path.join(self.out, "runs", case, f"seed{seed}")

    def attempts(self, case, seed):
        return load(self.run_dir(case, seed) + ".record.json")["attempts"]

    def test_table_matches_the_runs_and_a_second_call_reuses_them(self):
        path = self.write_study("reference: full\ncases:\n  - {name: full}\n  - {name: half, set: {run.end_time: 0.5}}")
        r = study(path, "--out", self.out)
        self.assertEqual(r.returncode, 0, r.stdout + r.stderr)
        summary = load(os.path.join(self.out, "summary.json"))
        self.assertTrue(summary["complete"])
        for case, end in (("full", 1.0), ("half", 0.5)):
            runs = [load(os.path.join(self.run_dir(case, s), "summary.json")) for s in (7, 8)]
            m = summary["cases"][case]["metrics"]
            self.assertAlmostEqual(m["probes.exx"]["mean"], 0.01 * end, places=12)
            self.assertEqual(m["probes.exx"]["sd"], 0.0)
            tips = [r["counts"]["active_tips"] for r in runs]
            self.assertNotEqual(tips[0], tips[1])  # the fake growth's count depends on the seed's parity
            mean = sum(tips) / 2
            sd = math.sqrt(sum((t - mean) ** 2 for t in tips))
            self.assertAlmostEqual(m["counts.active_tips"]["mean"], mean)
            self.assertAlmostEqual(m["counts.active_tips"]["sd"], sd)
            half_width = 12.706204736174707 * sd / math.sqrt(2)  # t(0.975, 1 dof) = tan(0.475 π)
            self.assertAlmostEqual(m["counts.active_tips"]["ci95"][0], mean - half_width, places=6)
            self.assertAlmostEqual(m["counts.active_tips"]["ci95"][1], mean + half_width, places=6)
        self.assertAlmostEqual(summary["cases"]["half"]["metrics"]["probes.exx"]["relative_to_reference"], -0.5)
        table = read(os.path.join(self.out, "summary.md"))
        self.assertIn("| half |", table)
        self.assertNotIn("INCOMPLETE", table)
        self.assertGreater(os.path.getsize(os.path.join(self.out, "summary.png")), 1000)
        self.assertEqual(len(read(os.path.join(self.out, "results.csv")).splitlines()), 5)
        stamp = os.path.getmtime(os.path.join(self.run_dir("full", 7), "summary.json"))
        again = study(path, "--out", self.out)
        self.assertEqual(again.returncode, 0, again.stderr)
        self.assertIn("4 runs: 4 reuse", again.stdout)
        self.assertEqual(os.path.getmtime(os.path.join(self.run_dir("full", 7), "summary.json")), stamp)
        self.assertEqual(len(self.attempts("full", 7)), 1)

    def test_a_changed_override_reruns_and_another_build_stops(self):
        case = "cases:\n  - {name: mesh, set: {domain.divisions: %s}}"
        path = self.write_study(case % "[6, 3, 3]")
        self.assertEqual(study(path, "--out", self.out).returncode, 0)
        self.assertIn("divisions: [6, 3, 3]", read(os.path.join(self.run_dir("mesh", 7), "config.yaml")))
        path = self.write_study(case % "[8, 4, 4]")
        r = study(path, "--out", self.out)
        self.assertEqual(r.returncode, 0, r.stdout + r.stderr)
        self.assertIn("mesh/seed7: stale-config: the run on disk is another config: "
                      "domain.divisions: [6, 3, 3] → [8, 4, 4]", r.stdout)
        self.assertIn("rerun", r.stderr)
        for seed in (7, 8):
            self.assertIn("divisions: [8, 4, 4]", read(os.path.join(self.run_dir("mesh", seed), "config.yaml")))
            self.assertEqual([a["mode"] for a in self.attempts("mesh", seed)], ["fresh"])
        # The same config from another build (a different angio-run binary) is not reused, and not
        # rerun without being asked: the study stops and says why.
        other = os.path.join(self.dir, "bin", "angio-run")
        os.makedirs(os.path.dirname(other))
        shutil.copy(ARGS["angio_run"], other)
        with open(other, "ab") as f:
            f.write(b"\0")
        r = study(path, "--out", self.out, angio_run=other)
        self.assertEqual(r.returncode, 2, r.stdout + r.stderr)
        self.assertIn("mesh/seed7: made by build", r.stderr)
        self.assertIn("--rerun-stale", r.stderr)
        r = study(path, "--out", self.out, "--rerun-stale", angio_run=other)
        self.assertEqual(r.returncode, 0, r.stdout + r.stderr)
        self.assertEqual(len(self.attempts("mesh", 7)), 1)  # a fresh record for the new build's run

    def test_a_failing_case_makes_the_study_incomplete(self):
        crash = ARGS["fake"]
        path = self.write_study("cases:\n  - {name: full}\n  - name: crash\n    set:\n"
                                f"      mechanics.launch.command: ['{crash}', --role, mechanics, --crash-at-step, '1']")
        r = study(path, "--out", self.out)
        self.assertEqual(r.returncode, 1, r.stdout + r.stderr)
        summary = load(os.path.join(self.out, "summary.json"))
        self.assertFalse(summary["complete"])
        self.assertEqual(sorted(summary["failed_runs"]), ["crash/seed7 (failed)", "crash/seed8 (failed)"])
        self.assertIsNone(summary["cases"]["crash"]["metrics"]["probes.exx"]["mean"])
        self.assertEqual(summary["cases"]["full"]["metrics"]["probes.exx"]["n"], 2)
        self.assertIn("INCOMPLETE: 2 of 4 runs", read(os.path.join(self.out, "summary.md")))
        # A failed run is not silently redone by the next invocation.
        again = study(path, "--out", self.out)
        self.assertEqual(again.returncode, 2)
        self.assertIn("failed in an earlier study invocation", again.stderr)
        self.assertIn("--rerun-failed", again.stderr)
        report = study(path, "--out", self.out, "--report")
        self.assertEqual(report.returncode, 1)
        self.assertIn("INCOMPLETE", report.stdout)

    def test_study_file_errors_name_the_line(self):
        path = self.write_study("cases:\n  - {name: full}\n  - {name: full}")
        r = study(path, "--dry-run")
        self.assertEqual(r.returncode, 2)
        self.assertIn(f"{path}:9:", r.stderr)  # the second case
        self.assertIn("case 'full' appears twice", r.stderr)
        path = self.write_study("cases:\n  - {name: full, sett: {}}", name="t")
        r = study(path, "--dry-run")
        self.assertIn(f"{path}:8:", r.stderr)
        self.assertIn("unknown key 'sett'", r.stderr)
        path = self.write_study("design:\n  one_at_a_time: {vary: [growth.branch_rate], fractions: [0]}", name="v")
        r = study(path, "--dry-run")
        self.assertIn(f"{path}:8:", r.stderr)
        self.assertIn("fractions must be", r.stderr)
        # An override angio-run rejects stops the study before any run, with angio-run's reason.
        path = self.write_study("cases:\n  - {name: full}\n  - {name: bad, set: {growth.branch_rate: -1}}", name="u")
        r = study(path, "--out", self.out)
        self.assertEqual(r.returncode, 2)
        self.assertIn("case bad seed 7: angio-run rejects its config", r.stderr)
        self.assertIn("growth.branch_rate", r.stderr)
        self.assertFalse(os.path.exists(self.out))

    def test_dry_run_commands_work_in_a_shell(self):
        path = self.write_study("cases:\n  - {name: 'mesh [8,4,4]', set: {domain.divisions: [8, 4, 4], "
                                "growth.alignment_region: [0, 0, 0, 100, 100, 100]}}", seeds="[3]")
        r = study(path, "--out", self.out, "--dry-run")
        self.assertEqual(r.returncode, 0, r.stderr)
        self.assertFalse(os.path.exists(self.out))
        line = next(l for l in r.stdout.splitlines() if l.startswith("mesh [8,4,4]/seed3: new: "))
        command = line.split(": new: ", 1)[1]
        self.assertIn("'domain.divisions=[8, 4, 4]'", command)
        os.makedirs(os.path.join(self.out, "runs", "mesh [8,4,4]"))
        pasted = subprocess.run(["bash", "-c", command], capture_output=True, text=True)
        self.assertEqual(pasted.returncode, 0, pasted.stderr)
        config = read(os.path.join(self.run_dir("mesh [8,4,4]", 3), "config.yaml"))
        self.assertIn("divisions: [8, 4, 4]", config)
        self.assertIn("seed: 3", config)
        # A run made by hand with the printed command is that run: the study reuses it... once it
        # knows the build (a run without the study's record is of an unknown build).
        r = study(path, "--out", self.out, "--dry-run")
        self.assertIn("stale-build", r.stdout)
        self.assertTrue(r.stdout.splitlines()[-1].startswith("then: cd "))

    def test_one_at_a_time_design_gives_the_normalised_sensitivity(self):
        # probes.exx = 0.01 end_time exactly, so S(end_time) = 1 for every change.
        path = self.write_study("parameters: {T: run.end_time, r: growth.branch_rate}\n"
                                "design:\n  one_at_a_time: {vary: [T, r], fractions: [-0.5, 0.5], "
                                "metrics: [probes.exx, counts.active_tips]}", seeds="[7]")
        r = study(path, "--out", self.out)
        self.assertEqual(r.returncode, 0, r.stdout + r.stderr)
        summary = load(os.path.join(self.out, "summary.json"))
        self.assertEqual(summary["reference"], "baseline")
        self.assertEqual(sorted(summary["cases"]), sorted(["baseline", "T-50%", "T+50%", "r-50%", "r+50%"]))
        self.assertEqual(summary["cases"]["r+50%"]["overrides"]["growth.branch_rate"], 0.15)
        self.assertEqual(summary["cases"]["T-50%"]["overrides"]["run.end_time"], 0.5)
        s = {(x["parameter"], x["fraction"], x["metric"]): x["sensitivity"] for x in summary["sensitivity"]}
        self.assertAlmostEqual(s[("T", -0.5, "probes.exx")], 1.0, places=12)
        self.assertAlmostEqual(s[("T", 0.5, "probes.exx")], 1.0, places=12)
        self.assertAlmostEqual(s[("r", 0.5, "probes.exx")], 0.0, places=12)
        self.assertIn("## Normalised sensitivity", read(os.path.join(self.out, "summary.md")))
        self.assertGreater(os.path.getsize(os.path.join(self.out, "sensitivity.png")), 1000)

    def test_factorial_design_crosses_every_dimension(self):
        path = self.write_study("parameters: {T: run.end_time}\n"
                                "design:\n  factorial: {T: [0.5, 1.0], domain.divisions: [[4, 2, 2], [2, 2, 2]]}",
                                seeds="{first: 3, count: 2}")
        r = study(path, "--out", self.out, "--dry-run")
        self.assertEqual(r.returncode, 0, r.stderr)
        self.assertIn("8 runs: 8 new", r.stdout)
        for name in ("T=0.5,domain.divisions=4x2x2", "T=1,domain.divisions=2x2x2"):
            self.assertIn(f"{name}/seed3: new:", r.stdout)
            self.assertIn(f"{name}/seed4: new:", r.stdout)

    def test_cases_runs_and_tables_only_the_chosen_cases(self):
        path = self.write_study("parameters: {T: run.end_time}\n"
                                "design:\n  factorial: {T: [0.5, 1.0], domain.divisions: [[4, 2, 2], [2, 2, 2]]}",
                                seeds="{first: 3, count: 1}")
        r = study(path, "--out", self.out, "--cases", "T=0.5,*;T=1,domain.divisions=2x2x2")
        self.assertEqual(r.returncode, 0, r.stderr)
        ran = sorted(os.listdir(os.path.join(self.out, "runs")))
        self.assertEqual([c for c in ran if c != "base-check"],
                         ["T=0.5,domain.divisions=2x2x2", "T=0.5,domain.divisions=4x2x2", "T=1,domain.divisions=2x2x2"])
        table = read(os.path.join(self.out, "summary.md"))
        self.assertNotIn("T=1,domain.divisions=4x2x2", table)
        bad = study(path, "--out", self.out, "--cases", "T=7*", "--dry-run")
        self.assertNotEqual(bad.returncode, 0)
        self.assertIn("no case matches; the cases are: T=0.5,domain.divisions=4x2x2", bad.stderr)

    def test_keep_summary_and_compress_shrink_a_finished_run(self):
        path = self.write_study("keep: summary\ncases:\n  - {name: full}", seeds="[7]")
        self.assertEqual(study(path, "--out", self.out).returncode, 0)
        run = self.run_dir("full", 7)
        self.assertEqual(sorted(os.listdir(run)), ["config.yaml", "growth.log", "mechanics.log", "stats.csv", "stats.csv-metadata.json",
                                                   "summary.json"])
        self.assertIn("1 runs: 1 reuse", study(path, "--out", self.out).stdout)
        path = self.write_study("keep: compress\ncases:\n  - {name: full}", name="c", seeds="[7]")
        out = os.path.join(self.dir, "c")
        self.assertEqual(study(path, "--out", out).returncode, 0)
        run = os.path.join(out, "runs", "full", "seed7")
        self.assertNotIn("trace.pb", os.listdir(run))
        with gzip.open(os.path.join(run, "trace.pb.gz")) as f:
            self.assertGreater(len(f.read()), 100)
        with tarfile.open(os.path.join(run, "frames.tar.gz")) as tar:
            names = tar.getnames()
        self.assertIn("mesh.pvd", names)
        self.assertIn("frames/mesh_0000.vtu", names)

    def test_a_second_invocation_on_the_same_folder_stops(self):
        path = self.write_study("cases:\n  - {name: full}", seeds="[7]")
        os.makedirs(self.out)
        with open(os.path.join(self.out, ".study.lock"), "a+") as held:
            fcntl.flock(held, fcntl.LOCK_EX | fcntl.LOCK_NB)
            held.write("pid 1 on elsewhere\n")
            held.flush()
            r = study(path, "--out", self.out)
        self.assertEqual(r.returncode, 2)
        self.assertIn("is in use by another study.py (pid 1 on elsewhere)", r.stderr)
        self.assertFalse(os.path.exists(self.run_dir("full", 7)))


class StudentT(unittest.TestCase):
    """The 95 % intervals' quantiles against closed forms and the normal limit."""

    def test_quantiles(self):
        sys.path.insert(0, os.path.dirname(ARGS["study"]))
        from angio_study.analysis import student_t_quantile
        for p in (0.6, 0.9, 0.975, 0.995):
            self.assertAlmostEqual(student_t_quantile(p, 1), math.tan(math.pi * (p - 0.5)), places=8)
            self.assertAlmostEqual(student_t_quantile(p, 2), (2 * p - 1) / math.sqrt(2 * p * (1 - p)), places=8)
        self.assertAlmostEqual(student_t_quantile(0.975, 1e7), 1.959963984540054, places=5)


if __name__ == "__main__":
    for arg in sys.argv[1:5]:
        key, value = arg.split("=", 1)
        ARGS[key] = value
    unittest.main(argv=[sys.argv[0]] + sys.argv[5:], verbosity=2)
