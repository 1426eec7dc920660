#!/usr/bin/python3
"""Every executable answers --version with one line (program, release, build id, protocol) and
exit 0, and an unknown option with a usage error (exit 2), never CLI11's internal codes;
angio-run's -v adds a line per mechanics solve, -q prints nothing.

  cli_habits_test.py bin=BUILD/bin"""
import os
import re
import subprocess
import sys
import unittest

ARGS = {}
PROGRAMS = ["angio-run", "angio-trace", "angio-growth", "angio-mechanics", "angio-keygen"]


class CliHabits(unittest.TestCase):
    def run_program(self, name, *args):
        return subprocess.run([os.path.join(ARGS["bin"], name), *args], capture_output=True, text=True, timeout=30)

    def test_version(self):
        builds = set()
        for name in PROGRAMS:
            done = self.run_program(name, "--version")
            self.assertEqual(done.returncode, 0, f"{name}: {done.stderr}")
            m = re.fullmatch(re.escape(name) + r" (\d+\.\d+\.\d+) \(build (\1\+\S+), protocol v(\d+)\)\n", done.stdout)
            self.assertIsNotNone(m, f"{name} --version printed {done.stdout!r}")
            builds.add(m.group(2))
        self.assertEqual(len(builds), 1, f"one build, one id: {builds}")

    def test_unknown_option_is_a_usage_error(self):
        for name in PROGRAMS:
            done = self.run_program(name, "--no-such-option")
            self.assertEqual(done.returncode, 2, f"{name}: exit {done.returncode}, {done.stderr}")
            self.assertTrue(done.stderr.strip(), f"{name}: a usage error says what is wrong")

    def test_verbose_adds_a_line_per_solve_and_quiet_none(self):
        """-v: under each step's line, one line per mechanics solve; -q: no progress at all."""
        import tempfile
        config = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "configs", "small.yaml")
        with tempfile.TemporaryDirectory() as d:
            common = [config, "--set", "run.end_time=1", "--set", "coupling.solves_per_step=2"]
            verbose = self.run_program("angio-run", *common, "-v", "--set", f"run.output_dir={d}/v")
            quiet = self.run_program("angio-run", *common, "-q", "--set", f"run.output_dir={d}/q")
        self.assertEqual(verbose.returncode, 0, verbose.stderr)
        steps = re.findall(r"^angio-run: step ", verbose.stderr, re.M)
        solves = re.findall(r"^angio-run:   solve ([12]): \d+ Newton iterations, \d+ cut-backs, \|R\|/\|R0\| ",
                            verbose.stderr, re.M)
        self.assertEqual(len(steps), 3, verbose.stderr)       # steps 0, 1, 2 to day 1
        self.assertEqual(solves, ["1", "2"] * 3, verbose.stderr)
        self.assertEqual(quiet.returncode, 0, quiet.stderr)
        self.assertEqual(quiet.stderr, "")


if __name__ == "__main__":
    import key_value_main
    key_value_main.run(ARGS)
