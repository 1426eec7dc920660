#!/usr/bin/python3
"""Mutated run configs against `angio-run --dry-run`: every one must be accepted or refused with
a clear error, never crash, hang or be refused without naming the file.

  tools/fuzz_configs.py [--count N] [--seed S] [--angio-run PATH] [--keep DIR] [--json OUT] [CONFIG ...]

Each mutant is one of the shipped scenes (default: every configs/*.yaml) changed in one to three
places, by one of two kinds of mutation:
  * structural, on the parsed document: a key removed, renamed or added; a value replaced by
    another type (string, list, map, bool, null), an extreme number (nan, ±inf, 0, −1, 1e308,
    a huge integer) or a list of the wrong length;
  * textual, on the file: a line deleted, duplicated or re-indented, a tab or a stray character
    inserted, the file truncated, a key duplicated, a non-UTF-8 byte.
Verdicts (one per mutant):
  accepted  exit 0 (a config that is still valid);
  refused   exit 2, and stderr's first line names the mutant's file (FILE:LINE:COL: key: reason,
            or FILE: reason where no line applies);
  FAILURE   anything else: another exit code, a signal, a timeout (20 s), or exit 2 whose
            message does not name the file. Each failure is printed with the mutant (kept in
            --keep DIR) and the command's output.
Exit status 0 when there is no failure, 1 otherwise. Deterministic for a given --seed.
"""
import argparse
import copy
import glob
import json
import os
import random
import re
import subprocess
import sys
import tempfile
import time

import yaml

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)
TIMEOUT_S = 20

EXTREMES = [float("nan"), float("inf"), float("-inf"), 0, -1, 1e308, -1e308, 2**63, 1e-320, 0.5]
KEYS = ["seed", "size", "divisions", "boundary", "magnitude", "time_scheme", "solves_per_step",
        "bogus_key", "end_time", "dt", "threads", "launch", "bind", "command"]


def paths_of(node, prefix=()):
    """Every (path, value) of a parsed YAML document, maps and lists descended."""
    yield prefix, node
    if isinstance(node, dict):
        for k, v in node.items():
            yield from paths_of(v, prefix + (k,))
    elif isinstance(node, list):
        for i, v in enumerate(node):
            yield from paths_of(v, prefix + (i,))


def parent_and_key(doc, path):
    node = doc
    for k in path[:-1]:
        node = node[k]
    return node, path[-1]


def other_type(rng, value):
    choices = ["text", [1, 2], {"x": 1}, True, None, rng.choice(EXTREMES)]
    if isinstance(value, list):
        choices += [value[:-1] if value else [0], value + value[-1:] if value else [], [str(v) for v in value]]
    if isinstance(value, (int, float)) and not isinstance(value, bool):
        choices += [str(value) + "x", -value, value * 1000]
    return rng.choice(choices)


def structural(rng, text):
    doc = yaml.safe_load(text)
    if not isinstance(doc, dict) or not doc:
        return text
    entries = [(p, v) for p, v in paths_of(doc) if p]
    path, value = rng.choice(entries)
    parent, key = parent_and_key(doc, path)
    action = rng.choice(["remove", "rename", "add", "retype", "retype", "extreme"])
    if action == "remove":
        del parent[key]
    elif action == "rename" and isinstance(parent, dict):
        parent[key + "x" if isinstance(key, str) else key] = parent.pop(key)
    elif action == "add" and isinstance(parent, dict):
        parent[rng.choice(KEYS)] = other_type(rng, value)
    elif action == "extreme":
        parent[key] = rng.choice(EXTREMES)
    else:
        parent[key] = other_type(rng, value)
    return yaml.safe_dump(doc, sort_keys=False, allow_unicode=True)  # writes nan / inf as .nan / .inf


def textual(rng, text):
    lines = text.splitlines(keepends=True)
    if not lines:
        return text + "\x00"
    i = rng.randrange(len(lines))
    action = rng.choice(["delete", "duplicate", "indent", "dedent", "tab", "char", "truncate",
                         "duplicate_key", "bytes"])
    if action == "delete":
        del lines[i]
    elif action == "duplicate" or action == "duplicate_key":
        lines.insert(i, lines[i])
    elif action == "indent":
        lines[i] = "   " + lines[i]
    elif action == "dedent":
        lines[i] = lines[i].lstrip(" ")
    elif action == "tab":
        lines[i] = "\t" + lines[i]
    elif action == "char":
        pos = rng.randrange(len(lines[i]) + 1)
        lines[i] = lines[i][:pos] + rng.choice(":{}[]&*!|>'\"%@`,#-?") + lines[i][pos:]
    elif action == "truncate":
        joined = "".join(lines)
        return joined[:rng.randrange(len(joined) + 1)]
    else:
        pos = rng.randrange(len(lines[i]) + 1)
        return ("".join(lines[:i]) + lines[i][:pos]).encode() + bytes([rng.randrange(0x80, 0x100)]) \
            + (lines[i][pos:] + "".join(lines[i + 1:])).encode()
    return "".join(lines)


def mutate(rng, text):
    """One to three mutations; returns bytes."""
    out = text
    for _ in range(rng.randint(1, 3)):
        if isinstance(out, bytes):
            break
        try:
            out = structural(rng, out) if rng.random() < 0.5 else textual(rng, out)
        except (yaml.YAMLError, KeyError, IndexError, TypeError):
            out = textual(rng, out)  # the text no longer parses: go on with text edits
    return out if isinstance(out, bytes) else out.encode()


def verdict(path, done):
    """accepted / refused / a failure's reason."""
    if done.returncode == 0:
        return "accepted", ""
    first = done.stderr.splitlines()[0] if done.stderr.strip() else ""
    if done.returncode == 2:
        if re.match(re.escape(path) + r"(:\d+:\d+)?: \S", first):
            return "refused", first
        return "FAILURE", "exit 2 without naming the file: " + (first or "(empty stderr)")
    if done.returncode < 0:
        return "FAILURE", f"killed by signal {-done.returncode}"
    return "FAILURE", f"exit {done.returncode}: {first}"


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("configs", nargs="*", help="base configs (default: configs/*.yaml)")
    ap.add_argument("--count", type=int, default=1000)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--angio-run", default=os.path.join(ROOT, "build", "bin", "angio-run"))
    ap.add_argument("--keep", help="folder for the mutants (default: a temporary one, removed)")
    ap.add_argument("--json", help="write the counts here")
    a = ap.parse_args()
    bases = a.configs or sorted(glob.glob(os.path.join(ROOT, "configs", "*.yaml")))
    texts = {b: open(b, encoding="utf-8").read() for b in bases}
    rng = random.Random(a.seed)
    folder = a.keep or tempfile.mkdtemp(prefix="angio-fuzz-configs-")
    os.makedirs(folder, exist_ok=True)
    counts = {"accepted": 0, "refused": 0, "FAILURE": 0}
    failures, slowest = [], 0.0
    t_start = time.monotonic()
    for n in range(a.count):
        base = rng.choice(bases)
        path = os.path.join(folder, f"mutant{n:05d}.yaml")
        with open(path, "wb") as f:
            f.write(mutate(rng, texts[base]))
        # The shipped configs name their output folder relative to the config: keep it inside.
        t0 = time.monotonic()
        try:
            done = subprocess.run([a.angio_run, "--dry-run", path], capture_output=True, text=True,
                                  errors="replace", timeout=TIMEOUT_S, cwd=folder)
            kind, why = verdict(path, done)
        except subprocess.TimeoutExpired:
            kind, why = "FAILURE", f"no answer in {TIMEOUT_S} s (hang)"
        slowest = max(slowest, time.monotonic() - t0)
        counts[kind] += 1
        if kind == "FAILURE":
            failures.append({"mutant": path, "base": base, "why": why})
            print(f"FAILURE {path} (from {os.path.relpath(base, ROOT)}): {why}", file=sys.stderr)
        elif not a.keep:
            os.remove(path)
    summary = {"mutants": a.count, "seed": a.seed, **counts, "slowest_s": round(slowest, 3),
               "wall_s": round(time.monotonic() - t_start, 1), "failures": failures}
    print(f"fuzz_configs: {a.count} mutants of {len(bases)} configs (seed {a.seed}): "
          f"{counts['accepted']} accepted, {counts['refused']} refused with FILE:LINE, "
          f"{counts['FAILURE']} failures; slowest answer {slowest:.2f} s, {summary['wall_s']} s in all")
    if a.json:
        with open(a.json, "w") as f:
            json.dump(summary, f, indent=1)
    if not a.keep and not failures:
        os.rmdir(folder)
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
