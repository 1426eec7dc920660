"""From a checked study to one plan per run: the angio-run command, its fully resolved config, and
the run key that decides whether an existing run directory is this run.

Run key = SHA-256 over (the resolved config that `angio-run BASE --set ... --dry-run` prints,
without run.output_dir, which is where the run is and not what it is) and the build id. The build
id is SHA-256 over the bytes of angio-run and of every program the config spawns (growth and
mechanics launch commands), so a rebuilt service with other code is another build, and a
rebuild that gives the same binaries is the same one. Remote services (launch.endpoint) are not
ours to hash: their build is outside the id, and the plan says so.

Layout of a study folder (OUT):
  plan.json                 every run, the study's resources; read by the Snakefile
  plan/CASE/seedN.json      one run's plan (the job's input): command, key, resolved config
  runs/CASE/seedN/          angio-run's own run directory
  runs/CASE/seedN.record.json  the job's record: key, build, attempts (fresh / resume)
  runs/CASE/seedN.log       angio-run's output, all attempts
  runs/CASE/seedN.done      Snakemake's target: written when the run completed (or was reused)
"""
import hashlib
import json
import os
import shutil
import subprocess

import yaml

from .spec import StudyError, expand_cases

PROGRESS = ["--progress", "quiet"]


def set_argument(key, value):
    """key=value for angio-run --set, the value as YAML flow text ([8, 4, 4], 0.003, true)."""
    text = yaml.safe_dump(value, default_flow_style=True, width=1 << 16).strip()
    if text.endswith("..."):
        text = text[:-3].strip()
    return f"{key}={text}"


def run_id(case, seed):
    return f"{case}/seed{seed}"


def angio_run_command(angio_run, base, sets, seed, run_dir):
    command = [angio_run, base, *PROGRESS, "--set", f"run.output_dir={run_dir}", "--set", f"run.seed={seed}"]
    for key, value in sets.items():
        command += ["--set", set_argument(key, value)]
    return command


def resolve(command, what):
    """The resolved config angio-run prints for a command (with --dry-run), as data."""
    result = subprocess.run(command + ["--dry-run"], capture_output=True, text=True)
    if result.returncode != 0:
        raise StudyError(f"{what}: angio-run rejects its config:\n{result.stderr.strip()}")
    return yaml.safe_load(result.stdout)


def identity(resolved):
    """The part of a resolved config that makes the run what it is: all of it but its location, and
    with each spawned program by name (the build id holds the program's bytes, so a build folder
    moved elsewhere is the same build, and another program of the same name is another build)."""
    config = json.loads(json.dumps(resolved))
    config.get("run", {}).pop("output_dir", None)
    for service in ("growth", "mechanics"):
        command = ((config.get(service) or {}).get("launch") or {}).get("command")
        if command:
            command[0] = os.path.basename(command[0])
    return config


def canonical(data):
    return json.dumps(data, sort_keys=True, separators=(",", ":"))


def file_digest(path, cache={}):
    path = os.path.realpath(path)
    stat = os.stat(path)
    stamp = (path, stat.st_size, stat.st_mtime_ns)
    if stamp not in cache:
        digest = hashlib.sha256()
        with open(path, "rb") as f:
            for block in iter(lambda: f.read(1 << 20), b""):
                digest.update(block)
        cache[stamp] = digest.hexdigest()
    return cache[stamp]


def spawned_program(program, angio_run, config_path):
    """The file a launch command runs, found as angio-run finds it (docs/orchestrator.md)."""
    if "/" in program:
        return os.path.normpath(os.path.join(os.path.dirname(config_path), program))
    beside = os.path.join(os.path.dirname(angio_run), program)
    if os.access(beside, os.X_OK):
        return beside
    return shutil.which(program)


def build_id(resolved, angio_run, config_path):
    """SHA-256 over angio-run and the programs the config spawns; names what was not hashed."""
    parts, unhashed = [("angio-run", file_digest(angio_run))], []
    for service in ("growth", "mechanics"):
        launch = (resolved.get(service) or {}).get("launch") or {}
        command = launch.get("command")
        if command:
            program = spawned_program(command[0], angio_run, config_path)
            if program and os.path.isfile(program):
                parts.append((service, file_digest(program)))
                continue
        unhashed.append(f"{service} ({launch.get('endpoint', 'program not found')})")
    return hashlib.sha256(canonical(parts).encode()).hexdigest()[:16], unhashed


def run_key(config, build):
    return hashlib.sha256((canonical(config) + build).encode()).hexdigest()[:16]


def config_differences(old, new, prefix=""):
    """The key paths at which two resolved configs differ, with both values."""
    if isinstance(old, dict) and isinstance(new, dict):
        out = []
        for key in sorted(set(old) | set(new)):
            out += config_differences(old.get(key), new.get(key), f"{prefix}{key}.")
        return out
    return [] if old == new else [f"{prefix[:-1]}: {json.dumps(old)} → {json.dumps(new)}"]


def make_plan(study, out, angio_run):
    """Every run of the study, resolved: a list of plans and the expanded cases. Fails with angio-run's
    own message for the first case it rejects, before anything runs."""
    base_command = angio_run_command(angio_run, study["base"], study["common"], study["seeds"][0],
                                     os.path.join(out, "runs", "base-check"))
    cases, reference = expand_cases(study, resolve(base_command, "the base config with the study's set"))
    plans = []
    for case in cases:
        for seed in study["seeds"]:
            run_dir = os.path.join(out, "runs", case["name"], f"seed{seed}")
            command = angio_run_command(angio_run, study["base"], case["set"], seed, run_dir)
            resolved = resolve(command, f"case {case['name']} seed {seed}")
            config = identity(resolved)
            build, unhashed = build_id(resolved, angio_run, study["base"])
            plans.append({"id": run_id(case["name"], seed), "case": case["name"], "seed": seed,
                          "run_dir": run_dir, "command": command, "angio_run": angio_run,
                          "key": run_key(config, build), "build": build, "unhashed": unhashed,
                          "config": config, "keep": study["keep"]})
    return cases, reference, plans


def plan_path(out, plan):
    return os.path.join(out, "plan", plan["case"], f"seed{plan['seed']}.json")


def record_path(plan):
    return plan["run_dir"] + ".record.json"


def log_path(plan):
    return plan["run_dir"] + ".log"


def write_if_changed(path, text):
    """Rewrites a file only when its content changes, so its mtime (Snakemake's rerun trigger) moves
    only then. Atomic: a reader never sees half a file."""
    try:
        with open(path) as f:
            if f.read() == text:
                return False
    except OSError:
        pass
    os.makedirs(os.path.dirname(path), exist_ok=True)
    tmp = f"{path}.tmp{os.getpid()}"
    with open(tmp, "w") as f:
        f.write(text)
    os.replace(tmp, path)
    return True


def write_plan(out, study, plans, threads, resources, launcher):
    for plan in plans:
        write_if_changed(plan_path(out, plan), json.dumps(plan, indent=1, sort_keys=True) + "\n")
    index = {"study": study["name"], "tool": launcher["tool"], "python": launcher["python"],
             "threads": threads, "resources": resources,
             "runs": [{"case": p["case"], "seed": p["seed"]} for p in plans]}
    write_if_changed(os.path.join(out, "plan.json"), json.dumps(index, indent=1) + "\n")
