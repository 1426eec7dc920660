#!/usr/bin/python3
"""The Python package (python/angiocosim) on a real run: the trace reader against angio-trace and
stats.csv, the run loader against the run directory; and the reader on damaged copies: a cut-off
file and a flipped byte end the reading with the cause, and nothing after the damage is returned.

  python_trace_test.py pythonpath=BUILD/python angio_run=BUILD/bin/angio-run angio_trace=BUILD/bin/angio-trace configs=configs"""
import csv
import os
import re
import shutil
import subprocess
import sys
import tempfile
import unittest

ARGS = {}


class PythonTraceReader(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        sys.path.insert(0, ARGS["pythonpath"])
        global trace
        from angiocosim import trace  # noqa: F401 (the module under test)
        cls.dir = tempfile.mkdtemp(prefix="angio-pytrace-")
        cls.run_dir = os.path.join(cls.dir, "run")
        subprocess.run([ARGS["angio_run"], os.path.join(ARGS["configs"], "small.yaml"), "-q",
                        "--set", f"run.output_dir={cls.run_dir}"], check=True)
        cls.path = os.path.join(cls.run_dir, "trace.pb")

    @classmethod
    def tearDownClass(cls):
        shutil.rmtree(cls.dir)

    def read_all(self, path):
        with trace.open(path) as t:
            return t, list(t.records())

    def test_the_records_are_the_ones_angio_trace_reads(self):
        t, records = self.read_all(self.path)
        self.assertTrue(t.complete, t.problem)
        summary = subprocess.run([ARGS["angio_trace"], "summary", self.path], capture_output=True, text=True,
                                 check=True).stdout
        self.assertEqual(len(records), int(re.search(r"records: (\d+)", summary).group(1)))
        self.assertIn(t.header.run_id, summary)
        with open(os.path.join(self.run_dir, "stats.csv")) as f:
            rows = list(csv.DictReader(f))
        # eyy as angio-run's box probe reads it: u_y at (x_max, y_min, z_max) over the box's y extent
        # (the corner (x_max, y_max, z_max) it is measured from sits on the y symmetry plane).
        eyy, corner, extent = {}, None, None
        for r in records:
            e = r.envelope()
            if r.direction == "REQUEST" and e.HasField("init") and corner is None:
                x = e.init.mesh.node_coordinates
                pts = [(x[i], x[i + 1], x[i + 2]) for i in range(0, len(x), 3)]
                lo = [min(p[k] for p in pts) for k in range(3)]
                hi = [max(p[k] for p in pts) for k in range(3)]
                corner, extent = pts.index((hi[0], lo[1], hi[2])), hi[1] - lo[1]
            if r.direction == "REPLY" and e.HasField("mechanics_reply"):
                eyy[e.step] = e.mechanics_reply.kinematics.displacement[3 * corner + 1] / extent
        for row in rows:  # stats.csv prints 10 significant digits of the same double
            self.assertAlmostEqual(eyy[int(row["step"])], float(row["eyy"]),
                                   delta=1e-9 * max(1e-30, abs(float(row["eyy"]))) + 1e-300)
        kinds = {(r.channel, r.direction) for r in records}
        self.assertEqual(kinds, {("growth", "REQUEST"), ("growth", "REPLY"), ("mechanics", "REQUEST"),
                                 ("mechanics", "REPLY")})

    def test_a_cut_off_trace_says_so_and_keeps_the_whole_records(self):
        _, whole = self.read_all(self.path)
        cut = os.path.join(self.dir, "cut.pb")
        data = open(self.path, "rb").read()
        with open(cut, "wb") as f:
            f.write(data[:len(data) * 2 // 3])
        t, records = self.read_all(cut)
        self.assertFalse(t.complete)
        self.assertIn("cut off", t.problem)
        self.assertLess(len(records), len(whole))
        self.assertEqual([r.message.SerializeToString() for r in records],
                         [r.message.SerializeToString() for r in whole[:len(records)]])

    def test_a_flipped_byte_fails_its_record_checksum(self):
        data = bytearray(open(self.path, "rb").read())
        data[len(data) // 2] ^= 0x10
        bad = os.path.join(self.dir, "bad.pb")
        with open(bad, "wb") as f:
            f.write(bytes(data))
        t, records = self.read_all(bad)
        self.assertFalse(t.complete)
        self.assertRegex(t.problem, r"checksum mismatch|cut off|length is damaged")

    def test_the_run_directory_loads_as_numpy_columns(self):
        from angiocosim import run
        r = run.load(self.run_dir)
        self.assertEqual(r.status, "completed")
        with open(os.path.join(self.run_dir, "stats.csv")) as f:
            rows = list(csv.DictReader(f))
        self.assertEqual(len(r.stats["eyy"]), len(rows))
        self.assertEqual(float(r.stats["eyy"][-1]), float(rows[-1]["eyy"]))
        self.assertAlmostEqual(r.summary["probes"]["eyy"], float(rows[-1]["eyy"]), delta=1e-9)
        self.assertEqual(r.units["time"], "d")
        self.assertEqual(len(r.frames["mesh"]), r.summary["frames"])
        self.assertTrue(all(os.path.exists(p) for _, p in r.frames["mesh"] + r.frames["vessels"]))
        self.assertEqual(r.frames["mesh"][-1][0], r.summary["end_time"])

    def test_a_file_that_is_not_a_trace_is_refused(self):
        other = os.path.join(self.run_dir, "stats.csv")
        with self.assertRaises(trace.TraceError):
            trace.open(other)


if __name__ == "__main__":
    import key_value_main
    key_value_main.run(ARGS)
