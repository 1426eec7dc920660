"""One run of a study, as a Snakemake job: decide from what is on disk whether this run exists
already (reuse), was cut short (resume), is another run (stale), or is new; run angio-run; shrink
the finished run's bulk outputs; write the .done target.

The decision (`decide`) is the same function the driver uses for its preflight report, so what
`study.py --dry-run` announces is what the jobs do.

Signals: the job never forwards a signal. Slurm signals every process of a job step (time limit,
`--signal`, requeue, preemption) and a terminal's Ctrl-C reaches the foreground group, so
angio-run gets its SIGTERM/SIGINT itself; the job only notes it and waits for angio-run to leave
its run directory in order (checkpointed or interrupted) before it exits.
"""
import gzip
import json
import os
import resource
import shutil
import signal
import socket
import subprocess
import sys
import tarfile
import time

import yaml

from .plan import PROGRESS, config_differences, identity, log_path, record_path, write_if_changed

INVOCATION_ENV = "ANGIO_STUDY_INVOCATION"      # one id per study.py invocation (set by the driver)
RERUN_STALE_ENV = "ANGIO_STUDY_RERUN_STALE"    # 1: rerun runs of another build instead of stopping
RERUN_FAILED_ENV = "ANGIO_STUDY_RERUN_FAILED"  # 1: rerun runs that failed in an earlier invocation
# The runs a job does not redo unless the study was started with the option that says so.
RERUN_OPTION = {"stale-build": (RERUN_STALE_ENV, "--rerun-stale"), "failed-before": (RERUN_FAILED_ENV, "--rerun-failed")}
BULK = ("trace.pb", "frames", "mesh.pvd", "vessels.pvd")


def load_json(path):
    try:
        with open(path) as f:
            return json.load(f)
    except (OSError, ValueError):
        return None


class OnDisk:
    """What a run directory holds: where it is (RUN or RUN.partial), its status, its checkpoints."""

    def __init__(self, run_dir):
        self.where, self.status, self.summary = None, "absent", None
        if os.path.isdir(run_dir):
            self.where = run_dir
            self.summary = load_json(os.path.join(run_dir, "summary.json"))
            self.status = (self.summary or {}).get("status", "unreadable")
        elif os.path.isdir(run_dir + ".partial"):
            self.where, self.status = run_dir + ".partial", "killed"
        self.checkpoints = []
        if self.where and os.path.isdir(os.path.join(self.where, "checkpoints")):
            self.checkpoints = sorted(os.listdir(os.path.join(self.where, "checkpoints")))

    def config(self):
        try:
            with open(os.path.join(self.where, "config.yaml")) as f:
                return identity(yaml.safe_load(f))
        except (OSError, yaml.YAMLError, TypeError, AttributeError):
            return None


class Decision:
    """reuse | resume | new | stale-config | stale-build | failed-before, with the reason in words."""

    def __init__(self, action, reason, disk):
        self.action, self.reason, self.disk = action, reason, disk


def decide(plan, invocation):
    disk = OnDisk(plan["run_dir"])
    if disk.status == "absent":
        return Decision("new", "no run directory yet", disk)
    record = load_json(record_path(plan)) or {}
    made_with = disk.config()
    if made_with is None:
        made_with = record.get("config")
    if made_with != plan["config"]:
        changes = config_differences(made_with, plan["config"]) if made_with else ["its config.yaml is unreadable"]
        return Decision("stale-config", "the run on disk is another config: " + "; ".join(changes), disk)
    if record.get("build") != plan["build"]:
        was = record.get("build", "unknown (no study record)")
        return Decision("stale-build", f"made by build {was}, this build is {plan['build']}", disk)
    if disk.status == "completed":
        return Decision("reuse", "completed, same config and build", disk)
    if disk.status == "failed" and record.get("invocation") != invocation:
        reason = (disk.summary or {}).get("reason", "?")
        return Decision("failed-before", f"failed in an earlier study invocation: {reason}", disk)
    where = f"from checkpoint {disk.checkpoints[-1]}" if disk.checkpoints else "from the start (no checkpoint)"
    return Decision("resume", f"{disk.status}, same config and build: continue {where}", disk)


def supports_resume(angio_run, cache={}):
    if angio_run not in cache:
        result = subprocess.run([angio_run, "--help"], capture_output=True, text=True)
        cache[angio_run] = "--resume" in result.stdout
    return cache[angio_run]


def remove_run(plan):
    for path in (plan["run_dir"], plan["run_dir"] + ".partial"):
        if os.path.isdir(path):
            shutil.rmtree(path)


def shrink(run_dir, keep):
    """Drops or compresses the bulk outputs of a completed run; keeps config.yaml, summary.json,
    stats.csv and the logs (all the analysis reads). Returns what it did, for the record."""
    done = []
    checkpoints = os.path.join(run_dir, "checkpoints")
    if keep != "all" and os.path.isdir(checkpoints):
        shutil.rmtree(checkpoints)  # a completed run is never resumed
        done.append("removed checkpoints/")
    present = [name for name in BULK if os.path.exists(os.path.join(run_dir, name))]
    if keep == "compress":
        trace = os.path.join(run_dir, "trace.pb")
        if os.path.exists(trace):
            with open(trace, "rb") as src, gzip.open(trace + ".gz.tmp", "wb", compresslevel=6) as dst:
                shutil.copyfileobj(src, dst, 1 << 20)
            os.replace(trace + ".gz.tmp", trace + ".gz")
            os.remove(trace)
            done.append("trace.pb → trace.pb.gz")
        frames = [name for name in present if name != "trace.pb"]
        if frames:
            with tarfile.open(os.path.join(run_dir, "frames.tar.gz.tmp"), "w:gz") as tar:
                for name in frames:
                    tar.add(os.path.join(run_dir, name), arcname=name)
            os.replace(os.path.join(run_dir, "frames.tar.gz.tmp"), os.path.join(run_dir, "frames.tar.gz"))
            done.append(" ".join(frames) + " → frames.tar.gz")
            for name in frames:
                remove_path(os.path.join(run_dir, name))
    elif keep == "summary":
        for name in present:
            remove_path(os.path.join(run_dir, name))
        if present:
            done.append("removed " + " ".join(present))
    return done


def remove_path(path):
    if os.path.isdir(path):
        shutil.rmtree(path)
    elif os.path.exists(path):
        os.remove(path)


def say(plan, text):
    print(f"study: {plan['id']}: {text}", file=sys.stderr, flush=True)


def run_angio(command, log):
    """Runs angio-run to its end. A SIGTERM/SIGINT to this job is noted, not acted on: angio-run got
    it too and is writing its checkpoint."""
    received = []
    previous = {s: signal.signal(s, lambda n, _f: received.append(n)) for s in (signal.SIGTERM, signal.SIGINT)}
    try:
        with open(log, "a") as out:
            out.write(f"\n=== {time.strftime('%Y-%m-%d %H:%M:%S')} {' '.join(command)}\n")
            out.flush()
            child = subprocess.Popen(command, stdout=out, stderr=subprocess.STDOUT)
            while True:
                try:
                    return child.wait(), received
                except InterruptedError:
                    continue
    finally:
        for s, handler in previous.items():
            signal.signal(s, handler)


NO_VALID_CHECKPOINT = 4  # angio-run --resume: every checkpoint failed its checks (docs/orchestrator.md)


def settle(plan, decision):
    """What this job does about the run: 'reuse', 'resume' or 'new' (after clearing what is on disk
    when it is not this run), or an exit status when it must not touch the run."""
    action = decision.action
    if action == "stale-config":
        say(plan, f"rerun: {decision.reason}")
    elif action in RERUN_OPTION:
        env, option = RERUN_OPTION[action]
        if os.environ.get(env) != "1":
            say(plan, f"stop: {decision.reason} (study.py {option} reruns it)")
            return 2
        say(plan, f"rerun: {decision.reason}")
    elif action == "resume" and not (decision.disk.checkpoints and supports_resume(plan["angio_run"])):
        why = "no checkpoint" if not decision.disk.checkpoints else "this angio-run has no --resume"
        say(plan, f"{decision.disk.status}: starting over ({why})")
    else:
        return action
    remove_run(plan)
    return "new"


def attempt(plan, record, action, disk, invocation):
    """One angio-run (fresh or --resume), recorded before it starts and after it ends."""
    command = plan["command"] if action == "new" else [plan["angio_run"], "--resume", disk.where, *PROGRESS]
    entry = {"mode": "fresh" if action == "new" else "resume",
             "from": disk.checkpoints[-1] if action == "resume" else None,
             "host": socket.gethostname(), "slurm_job": os.environ.get("SLURM_JOB_ID"),
             "slurm_restarts": os.environ.get("SLURM_RESTART_COUNT"),
             "started": time.strftime("%Y-%m-%dT%H:%M:%S%z")}
    record["attempts"].append(entry)
    write_record(plan, record)
    say(plan, "running" if action == "new" else f"resuming {disk.status} run from {entry['from']}")
    os.makedirs(os.path.dirname(plan["run_dir"]), exist_ok=True)
    started, cpu = time.monotonic(), resource.getrusage(resource.RUSAGE_CHILDREN)
    code, received = run_angio(command, log_path(plan))
    used = resource.getrusage(resource.RUSAGE_CHILDREN)
    after = decide(plan, invocation).disk
    entry.update({"exit": code, "status": after.status, "wall_s": round(time.monotonic() - started, 3),
                  "cpu_s": round(used.ru_utime + used.ru_stime - cpu.ru_utime - cpu.ru_stime, 3),
                  "signals": [signal.Signals(s).name for s in received]})
    write_record(plan, record)
    return code, after


def job(plan_file, done_file):
    """Snakemake's rule `run`: exit 0 with done_file written when the run is complete."""
    with open(plan_file) as f:
        plan = json.load(f)
    invocation = os.environ.get(INVOCATION_ENV, "")
    decision = decide(plan, invocation)
    action = settle(plan, decision)
    if isinstance(action, int):
        return action
    record = load_json(record_path(plan)) or {}
    if record.get("key") != plan["key"]:
        record = {"key": plan["key"], "build": plan["build"], "config": plan["config"], "attempts": []}
    record["invocation"] = invocation
    if action == "reuse":
        record["bulk"] = record.get("bulk", []) + shrink(plan["run_dir"], plan["keep"])
        write_record(plan, record)
        return finish(plan, done_file, "reused")
    code, disk = attempt(plan, record, action, decision.disk, invocation)
    if action == "resume" and code == NO_VALID_CHECKPOINT:
        say(plan, "no valid checkpoint: starting over")
        remove_run(plan)
        code, disk = attempt(plan, record, "new", OnDisk(plan["run_dir"]), invocation)
    if disk.status == "completed":
        record["bulk"] = shrink(plan["run_dir"], plan["keep"])
        write_record(plan, record)
        return finish(plan, done_file, f"completed in {record['attempts'][-1]['wall_s']:.0f} s")
    reason = (disk.summary or {}).get("reason", "")
    say(plan, f"{disk.status} (angio-run exit {code}{', ' + reason if reason else ''}; log {log_path(plan)})"
        + (f"; {len(disk.checkpoints)} checkpoint(s): a retry resumes" if disk.checkpoints else ""))
    return 1


def write_record(plan, record):
    write_if_changed(record_path(plan), json.dumps(record, indent=1, sort_keys=True) + "\n")


def finish(plan, done_file, what):
    say(plan, what)
    write_if_changed(done_file, json.dumps({"key": plan["key"], "status": "completed"}) + "\n")
    return 0
