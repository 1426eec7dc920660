#!/usr/bin/python3
"""tools/plot_run.py: one run, several runs overlaid and as a band, a running run (RUN.partial, no
summary.json, a half-written last line), and a folder that is not a run (exit 1, the reason).

  plot_run_test.py plot=tools/plot_run.py"""
import json
import os
import subprocess
import sys
import tempfile
import unittest

ARGS = {}
HEADER = "step,time,tips,stress_sprouts,segments,length,branch_points,anastomoses,phi,exx,eyy,ezz,newton_iterations,wall_s"


def write_run(folder, name, scale, complete=True):
    path = os.path.join(folder, name if complete else name + ".partial")
    os.makedirs(path)
    with open(os.path.join(path, "stats.csv"), "w") as f:
        f.write(HEADER + "\n")
        for step in range(5):
            t = 0.5 * step
            f.write(f"{step},{t},{100 + step},{110 + step},{10 * step},{5.0 * step},{step},{0},{1e-4 * step},"
                    f"0,{scale * t * t},{0.9 * scale * t * t},{3},{0.1}\n")
        if not complete:
            f.write("5,2.5,10")  # the line being written when the run was killed
    if complete:
        with open(os.path.join(path, "summary.json"), "w") as f:
            json.dump({"status": "completed", "seed": 1,
                       "alignment_histogram": {"bin_width_deg": 30.0, "fractions": [0.2, 0.3, 0.5]}}, f)
    return os.path.join(folder, name)


class PlotRun(unittest.TestCase):
    def plot(self, *args):
        return subprocess.run([sys.executable, ARGS["plot"], *args], capture_output=True, text=True)

    def test_one_several_a_band_and_a_running_run(self):
        with tempfile.TemporaryDirectory() as d:
            a, b = write_run(d, "a", 0.01), write_run(d, "b", 0.012)
            running = write_run(d, "c", 0.011, complete=False)
            for args in ([a], [a, b, "--labels", "LAC,UNC"], [a, b, running, "--band"], [running]):
                out = os.path.join(d, "plot.png")
                done = self.plot(*args, "-o", out)
                self.assertEqual(done.returncode, 0, f"{args}: {done.stderr}")
                self.assertGreater(os.path.getsize(out), 10000, args)
                os.remove(out)

    def test_not_a_run_is_refused_with_the_reason(self):
        with tempfile.TemporaryDirectory() as d:
            done = self.plot(d)
            self.assertEqual(done.returncode, 1)
            self.assertIn("no stats.csv", done.stderr)


if __name__ == "__main__":
    import key_value_main
    key_value_main.run(ARGS)
