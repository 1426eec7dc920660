#!/usr/bin/python3
"""The command examples of README.md and docs/*.md cannot rot: every command line in their code
blocks (fenced or indented, with backslash continuations joined), and every inline
`build/bin/angio-run ...` command without placeholders, is checked as far as it can be without
running a study:
  * angio-run CONFIG ...        runs with --dry-run added: the config, the --set keys and values
                                 must be valid (exit 0);
  * tools/study.py STUDY ...    runs with --dry-run (every case checked by angio-run --dry-run);
  * any other tool or angio-*   answers --help (exit 0), so its name and path are right;
  * scripts and benchmarks      exist and are executable (they would build or run);
  * every repository file a command names (configs, study files, tools) exists.
Placeholders (RUN, DIR, FILE.yaml, N, ...) and shell plumbing are skipped, and the test says
how many commands it checked.

  docs_commands_test.py root=REPO bin=BUILD/bin"""
import glob
import os
import re
import shlex
import subprocess
import sys
import tempfile
import unittest

ARGS = {}
PROGRAM = re.compile(r"^(build/bin/[a-z_-]+|tools/[a-z_]+\.(?:py|sh))\b")
PLACEHOLDER = re.compile(r"\b(RUN|DIR|FILE|CONFIG|STUDY|PART|TRACE|PATH|PREFIX|OUT|NAME|KEY|N)\b|X\.yaml|\.\.\.")


def code_lines(text):
    """Command lines of fenced (```) and indented (4 spaces) code blocks, continuations joined."""
    lines, in_fence, pending = [], False, ""
    for raw in text.splitlines():
        if raw.strip().startswith("```"):
            in_fence = not in_fence
            continue
        if not (in_fence or raw.startswith("    ")):
            pending = ""
            continue
        line = raw.strip()
        if pending:
            line = pending + " " + line
            pending = ""
        if line.endswith("\\"):
            pending = line[:-1].strip()
            continue
        lines.append(line)
    return lines


def inline_commands(text):
    return [m.group(1) for m in re.finditer(r"`(build/bin/angio-run [^`]+)`", text)]


def commands(root):
    found = []
    for path in [os.path.join(root, "README.md")] + sorted(glob.glob(os.path.join(root, "docs", "*.md"))):
        with open(path, encoding="utf-8") as f:
            text = f.read()
        for line in code_lines(text) + inline_commands(text):
            line = re.sub(r"\s+#.*$", "", line).strip()  # a trailing comment
            line = re.sub(r"^(PYTHONPATH|TMPDIR|CI)=\S+\s+", "", line)
            if PROGRAM.match(line) and not PLACEHOLDER.search(line) and not re.search(r"[|<>;&]|\$\(", line):
                found.append((os.path.relpath(path, root), line))
    return found


class DocsCommands(unittest.TestCase):
    def test_every_documented_command_is_valid(self):
        root, bin_dir = ARGS["root"], ARGS["bin"]
        checked, problems = 0, []
        with tempfile.TemporaryDirectory() as scratch:
            for doc, line in sorted(set(commands(root))):
                try:
                    argv = shlex.split(line)
                except ValueError as e:
                    problems.append(f"{doc}: {line}: {e}")
                    continue
                program = argv[0]
                exe = os.path.join(bin_dir, os.path.basename(program)) if program.startswith("build/bin/") \
                    else os.path.join(root, program)
                if not os.path.exists(exe):
                    problems.append(f"{doc}: {line}: {program} does not exist")
                    continue
                for a in argv[1:]:  # repository files the command names
                    if re.match(r"^(configs|tools|docs)/\S+\.(yaml|py|csv|sh)$", a) and not os.path.exists(os.path.join(root, a)):
                        problems.append(f"{doc}: {line}: {a} does not exist")
                name = os.path.basename(program)
                if name == "angio-run" and "--resume" not in argv and "--version" not in argv:
                    run = [exe] + [a for a in argv[1:] if a not in ("-q",)] + ["--dry-run"]
                elif name == "study.py":
                    run = [sys.executable, exe] + [a for a in argv[1:] if a not in ("--report",)] + \
                          ["--dry-run", "--out", os.path.join(scratch, "study")]
                    if "--slurm" in run:  # the dry run of a Slurm study needs no cluster, but no sbatch either
                        run = [a for a in run if a not in ("--slurm",)]
                elif name.endswith(".sh") or not (name.startswith("angio-") or name.endswith(".py")):
                    # scripts that set up and build, and the benchmarks (which run on any argument)
                    checked += 1
                    if not os.access(exe, os.X_OK):
                        problems.append(f"{doc}: {line}: not executable")
                    continue
                else:
                    run = ([sys.executable] if name.endswith(".py") else []) + [exe, "--help"]
                done = subprocess.run(run, cwd=root, capture_output=True, text=True, timeout=120)
                checked += 1
                if done.returncode != 0:
                    problems.append(f"{doc}: {line}\n    -> exit {done.returncode}: {(done.stderr or done.stdout).strip()[:300]}")
        print(f"docs commands: {checked} checked, {len(problems)} problems", file=sys.stderr)
        self.assertGreater(checked, 15, "the extraction found too few commands: is it still reading the docs?")
        self.assertEqual(problems, [], "\n".join(problems))


if __name__ == "__main__":
    import key_value_main
    key_value_main.run(ARGS)
