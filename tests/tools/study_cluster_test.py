#!/usr/bin/python3
"""A 2-case × 2-seed study of configs/small.yaml with the real services, run the two documented
ways: locally with two workers (`study.py STUDY -j 2`), and on a real single-node Slurm cluster
started on loopback (`study.py STUDY --slurm -j 4`) with one run's job requeued mid-run
(`scontrol requeue`), which must come back and resume from its checkpoint. The two combined
tables must be equal: resumed = uninterrupted, and Slurm = local.

  study_cluster_test.py study=... angio_run=... configs=... [StudySmall.test_local_two_workers]

The Slurm test skips with the reason where the cluster cannot start (not root, slurm-wlm or
munge not installed: `apt-get install slurm-wlm munge`)."""
import json
import os
import shutil
import subprocess
import sys
import tempfile
import time
import unittest

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from slurm_cluster import ClusterUnavailable, SlurmCluster  # noqa: E402

ARGS = {}
METRICS = ["probes.eyy", "probes.ezz", "counts.active_tips", "counts.stress_sprouts", "newton_iterations"]


def load(path):
    with open(path) as f:
        return json.load(f)


class StudySmall(unittest.TestCase):
    def setUp(self):
        self.dir = tempfile.mkdtemp(prefix="angio-study-small-")
        self.study = os.path.join(self.dir, "small_study.yaml")
        with open(self.study, "w") as f:
            f.write(f"""base: {ARGS['configs']}/small.yaml
seeds: [1, 2]
metrics: [{', '.join(METRICS)}]
# 3 days (12 steps) instead of 1, a checkpoint after every step: long enough to be cut mid-run.
set: {{run.end_time: 3.0, run.checkpoint_interval: 1, run.output_interval: 100}}
resources: {{runtime: 10, mem_mb: 500}}
cases:
  - {{name: b=0.004}}
  - {{name: b=0.003, set: {{mechanics.active_stress.decay: 0.003}}}}
""")

    def tearDown(self):
        shutil.rmtree(self.dir)

    def run_study(self, out, *extra, env=None):
        return subprocess.run(["/usr/bin/python3", ARGS["study"], self.study, "--out", out,
                               "--angio-run", ARGS["angio_run"], *extra], capture_output=True, text=True, env=env)

    def table(self, out):
        """The combined numbers: every case's metrics (mean, SD, n, interval) and every run's values."""
        summary = load(os.path.join(out, "summary.json"))
        self.assertTrue(summary["complete"], summary["failed_runs"])
        with open(os.path.join(out, "results.csv")) as f:
            rows = [line.rsplit(",", 1)[0] for line in f.read().splitlines()]  # without the run_dir column
        return {name: case["metrics"] for name, case in summary["cases"].items()}, rows

    def local(self):
        out = os.path.join(self.dir, "local")
        started = time.monotonic()
        r = self.run_study(out, "-j", "2")
        self.assertEqual(r.returncode, 0, r.stdout + r.stderr)
        print(f"\nlocal -j 2: {time.monotonic() - started:.1f} s", file=sys.stderr)
        return out

    def test_local_two_workers(self):
        out = self.local()
        cases, rows = self.table(out)
        self.assertEqual(len(rows), 5)
        for name in ("b=0.004", "b=0.003"):
            for seed in (1, 2):
                run = load(os.path.join(out, "runs", name, f"seed{seed}", "summary.json"))
                self.assertEqual(run["status"], "completed")
                self.assertEqual(run["seed"], seed)
            self.assertEqual(cases[name]["probes.eyy"]["n"], 2)
        # A shorter active-stress reach (larger b) contracts less: the cases are really different.
        self.assertGreater(cases["b=0.003"]["probes.eyy"]["mean"], cases["b=0.004"]["probes.eyy"]["mean"])
        # Two workers: some two runs overlapped in time.
        spans = []
        for name in ("b=0.004", "b=0.003"):
            for seed in (1, 2):
                attempt = load(os.path.join(out, "runs", name, f"seed{seed}.record.json"))["attempts"][0]
                start = time.mktime(time.strptime(attempt["started"][:19], "%Y-%m-%dT%H:%M:%S"))
                spans.append((start, start + attempt["wall_s"]))
        self.assertTrue(any(a[0] < b[1] and b[0] < a[1] for i, a in enumerate(spans) for b in spans[i + 1:]), spans)

    def test_slurm_requeue_resumes_and_the_table_equals_the_local_one(self):
        try:
            cluster = SlurmCluster(kill_wait=10).__enter__()
        except ClusterUnavailable as e:
            self.skipTest(f"Slurm cannot start here: {e}")
        try:
            local = self.table(self.local())
            out = os.path.join(self.dir, "slurm")
            started = time.monotonic()
            study = subprocess.Popen(["/usr/bin/python3", ARGS["study"], self.study, "--out", out,
                                      "--angio-run", ARGS["angio_run"], "--slurm", "-j", "4"],
                                     stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
                                     env=cluster.environment())
            victim, job_id = self.requeue_one_run_mid_way(out, cluster, study)
            output = study.communicate(timeout=600)[0]
            print(f"Slurm with one requeue: {time.monotonic() - started:.1f} s", file=sys.stderr)
            self.assertEqual(study.returncode, 0, output)
            record = load(victim + ".record.json")
            print("requeued run's attempts: " + json.dumps(record["attempts"]), file=sys.stderr)
            modes = [a["mode"] for a in record["attempts"]]
            self.assertEqual(modes[0], "fresh", record["attempts"])
            self.assertEqual(modes[-1], "resume", record["attempts"])
            self.assertIsNotNone(record["attempts"][-1]["from"])
            self.assertEqual({a["slurm_job"] for a in record["attempts"]}, {job_id})  # requeued, same job
            show = subprocess.run(["scontrol", "show", "job", job_id], capture_output=True, text=True,
                                  env=cluster.environment()).stdout
            self.assertIn("Restarts=1", show)
            self.assertEqual(self.table(out), local)
        finally:
            cluster.__exit__(None, None, None)

    def requeue_one_run_mid_way(self, out, cluster, study):
        """Waits until some run has written its third checkpoint and is still running, then requeues its
        Slurm job. Returns the run's folder and job id."""
        deadline = time.monotonic() + 300
        while time.monotonic() < deadline:
            self.assertIsNone(study.poll(), "the study ended before a run could be requeued")
            for case in ("b=0.004", "b=0.003"):
                for seed in (1, 2):
                    run = os.path.join(out, "runs", case, f"seed{seed}")
                    if os.path.isdir(os.path.join(run + ".partial", "checkpoints", "step_0003")):
                        record = load(run + ".record.json")
                        job_id = record["attempts"][-1]["slurm_job"]
                        r = subprocess.run(["scontrol", "requeue", job_id], capture_output=True, text=True,
                                           env=cluster.environment())
                        self.assertEqual(r.returncode, 0, r.stderr)
                        return run, job_id
            time.sleep(0.1)
        self.fail("no run reached its third checkpoint in 300 s")


if __name__ == "__main__":
    for arg in sys.argv[1:4]:
        key, value = arg.split("=", 1)
        ARGS[key] = value
    unittest.main(argv=[sys.argv[0]] + sys.argv[4:], verbosity=2)
