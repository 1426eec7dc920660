#!/usr/bin/python3
"""Run a study: one base config, cases (a design, a list, or both) crossed with seeds; one
angio-run per (case, seed), run by Snakemake, locally in parallel or as Slurm jobs; then a table
of summary.json metrics with mean ± SD and 95 % intervals per case, and for a one-at-a-time
design the normalised sensitivity (docs/studies.md).

  tools/study.py STUDY.yaml [-j N] [--out DIR]            local, N runs at a time
  tools/study.py STUDY.yaml --slurm -j N [--partition P]   one Slurm job per run, N queued at once
  tools/study.py STUDY.yaml --dry-run                      check every case, print what would run
  tools/study.py STUDY.yaml --report                       tables from the runs there are, run nothing

Every case's config is resolved by `angio-run --dry-run` before anything runs (a bad override
stops the study with angio-run's file:line or --set: message). A run is reused only when it is the
same run (resolved config and build: its run key); a run whose config changed is rerun, one of
another build stops the study unless --rerun-stale. A run cut short (killed, time limit,
requeued) resumes from its last checkpoint. A failed run makes the table INCOMPLETE and the exit
status 1. Exit 2: the study cannot start (bad file, bad case, folder in use, stale build).
"""
import argparse
import fnmatch
import fcntl
import getpass
import os
import shlex
import subprocess
import sys
import time
import uuid

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)

from angio_study import analysis, job, plan as planning  # noqa: E402
from angio_study.spec import StudyError, load_study  # noqa: E402

SNAKEFILE = os.path.join(HERE, "angio_study", "Snakefile")
SNAKEMAKE = "/usr/bin/snakemake"


def parse_arguments(argv):
    parser = argparse.ArgumentParser(description="run a study of angio-run configs over cases and seeds")
    parser.add_argument("study", help="study file (YAML)")
    parser.add_argument("--out", help="study folder (default runs/studies/NAME)")
    parser.add_argument("--angio-run", default=os.path.join(HERE, "..", "build", "bin", "angio-run"),
                        help="the angio-run executable (default build/bin/angio-run)")
    parser.add_argument("-j", "--jobs", type=int, default=1, help="runs at a time (local) or queued at once (--slurm)")
    parser.add_argument("--slurm", action="store_true", help="one Slurm batch job per run (Snakemake's --slurm)")
    parser.add_argument("--partition", help="Slurm partition (default: the cluster's default)")
    parser.add_argument("--account", help="Slurm account")
    parser.add_argument("--signal-grace", type=int, default=120,
                        help="seconds before the time limit at which Slurm sends SIGTERM (checkpoint), default 120")
    parser.add_argument("--restart-times", type=int, default=3,
                        help="resubmissions of a run that stopped early (time limit, node failure), default 3")
    parser.add_argument("--seeds", type=lambda text: [int(s) for s in text.split(",")], metavar="S1,S2,...",
                        help="run these seeds instead of the study's (a quick first look: --seeds 1)")
    parser.add_argument("--cases", metavar="PATTERN;...",
                        help="only the cases whose names match one of these shell patterns, separated by ';' (case "
                             "names hold commas), e.g. 'scheme=physical,*': that subset runs and is tabled alone")
    parser.add_argument("--dry-run", action="store_true", help="check every case, print the commands, run nothing")
    parser.add_argument("--report", action="store_true", help="write the tables from the runs there are, run nothing")
    parser.add_argument("--rerun-stale", action="store_true", help="rerun runs made by another build")
    parser.add_argument("--rerun-failed", action="store_true", help="rerun runs that failed in an earlier invocation")
    parser.add_argument("--snakemake-arg", action="append", default=[], metavar="ARG",
                        help="one more argument for Snakemake (repeatable)")
    return parser.parse_args(argv)


def resources(study, args):
    """The Snakemake resources of a run job: what sbatch asks for, and how the job gets its
    SIGTERM before the time limit and is requeued after a node failure or preemption."""
    res = {"runtime": study["resources"].get("runtime", 60), "mem_mb": study["resources"].get("mem_mb", 2000)}
    if args.slurm:
        res["slurm_extra"] = f"--requeue --signal=TERM@{args.signal_grace}"
        if args.partition:
            res["slurm_partition"] = args.partition
        if args.account:
            res["slurm_account"] = args.account
    return res


def snakemake_command(out, args):
    command = [SNAKEMAKE, "--snakefile", SNAKEFILE, "--config", f"plan={os.path.join(out, 'plan.json')}",
               "--keep-going", "--rerun-incomplete", "--quiet", "rules", "--printshellcmds"]
    if args.slurm:
        command += ["--slurm", "--jobs", str(args.jobs), "--restart-times", str(args.restart_times),
                    "--max-status-checks-per-second", "1", "--latency-wait", "60"]
    else:
        command += ["--cores", str(args.jobs)]
    return command + args.snakemake_arg


def preflight(plans, invocation, args):
    """What the jobs will do with each run, in words; the runs that stop the study."""
    decisions = [(p, job.decide(p, invocation)) for p in plans]
    counts = {}
    for _, d in decisions:
        counts[d.action] = counts.get(d.action, 0) + 1
    print(f"study: {len(plans)} runs: " + ", ".join(f"{n} {a}" for a, n in sorted(counts.items())), flush=True)
    blocking = []
    for p, d in decisions:
        if d.action in ("stale-config", "resume") or (d.action == "stale-build" and args.rerun_stale) \
                or (d.action == "failed-before" and args.rerun_failed):
            print(f"  {p['id']}: {d.action}: {d.reason}", flush=True)
        elif d.action in ("stale-build", "failed-before"):
            blocking.append((p, d))
    return decisions, blocking


def lock_folder(out):
    """An exclusive lock on the study folder for this invocation: a second study.py on the same
    folder stops at once instead of racing the first one's runs (Snakemake's own lock is the
    second line: it refuses a DAG whose outputs another Snakemake holds)."""
    os.makedirs(out, exist_ok=True)
    handle = open(os.path.join(out, ".study.lock"), "a+")
    try:
        fcntl.flock(handle, fcntl.LOCK_EX | fcntl.LOCK_NB)
    except BlockingIOError:
        handle.seek(0)
        raise StudyError(f"{out} is in use by another study.py ({handle.read().strip() or 'unknown'}); "
                         "wait for it, or give this one another --out")
    handle.seek(0)
    handle.truncate()
    handle.write(f"pid {os.getpid()} on {os.uname().nodename} since {time.strftime('%Y-%m-%d %H:%M:%S')}\n")
    handle.flush()
    return handle


def oat_metrics(study):
    design = study["design"]
    if not design or design["kind"] != "one_at_a_time":
        return []
    return design["metrics"] or [m for m in study["metrics"] if m.startswith("probes.")] or study["metrics"]


def chosen_cases(patterns, cases, reference, plans):
    """The cases (and their runs) whose names match one of the ';'-separated shell patterns: a
    subset runs and is tabled on its own; the reference case stays only if it is chosen."""
    wanted = [p for p in patterns.split(";") if p]
    chosen = [c for c in cases if any(fnmatch.fnmatchcase(c["name"], p) for p in wanted)]
    if not chosen:
        raise StudyError(f"--cases {patterns}: no case matches; the cases are: " + ", ".join(c["name"] for c in cases))
    names = {c["name"] for c in chosen}
    return chosen, reference if reference in names else None, [p for p in plans if p["case"] in names]


def main(argv):
    if argv[:1] == ["job"]:
        return job.job(argv[1], argv[2])
    args = parse_arguments(argv)
    try:
        study = load_study(args.study)
        if args.seeds:
            study["seeds"] = args.seeds
        out = os.path.abspath(args.out or os.path.join("runs", "studies", study["name"]))
        angio_run = os.path.abspath(args.angio_run)
        if not os.access(angio_run, os.X_OK):
            raise StudyError(f"{args.angio_run}: not an executable (build first: tools/setup.sh)")
        invocation = uuid.uuid4().hex[:12]
        cases, reference, plans = planning.make_plan(study, out, angio_run)
        if args.cases:
            cases, reference, plans = chosen_cases(args.cases, cases, reference, plans)
        if args.report:
            return report(study, out, cases, reference, plans)
        decisions, blocking = preflight(plans, invocation, args)
        if args.dry_run:
            for p, d in decisions:
                print(f"{p['id']}: {d.action}: " + shlex.join(p["command"]))
            print("then: cd " + shlex.quote(out) + " && " + shlex.join(snakemake_command(out, args)))
            return 0
        if blocking:
            for p, d in blocking:
                print(f"study: {p['id']}: {d.reason}", file=sys.stderr)
            option = "--rerun-stale" if any(d.action == "stale-build" for _, d in blocking) else "--rerun-failed"
            raise StudyError(f"{len(blocking)} runs above are not reused and not rerun without {option} "
                             "(or remove their run directories)")
        lock = lock_folder(out)
        planning.write_plan(out, study, plans, study["resources"].get("threads", 1), resources(study, args),
                            {"tool": os.path.abspath(__file__), "python": sys.executable})
        env = dict(os.environ, **{job.INVOCATION_ENV: invocation, job.RERUN_STALE_ENV: str(int(args.rerun_stale)),
                                  job.RERUN_FAILED_ENV: str(int(args.rerun_failed))})
        env.setdefault("USER", getpass.getuser())  # Snakemake's Slurm executor reads it
        started = time.monotonic()
        engine = subprocess.Popen(snakemake_command(out, args), cwd=out, env=env)
        try:
            engine.wait()
        except KeyboardInterrupt:  # Snakemake and angio-run got the Ctrl-C too: let them stop in order
            engine.wait()
            print("study: interrupted; runs cut short resume at the next call", file=sys.stderr)
            return 130
        finally:
            lock.close()
        print(f"study: Snakemake exit {engine.returncode} after {time.monotonic() - started:.0f} s", flush=True)
        return report(study, out, cases, reference, plans)
    except StudyError as e:
        print(f"study: {e}", file=sys.stderr)
        return 2


def report(study, out, cases, reference, plans):
    os.makedirs(out, exist_ok=True)
    rows = analysis.collect(plans, study["metrics"])
    failed = analysis.write_outputs(study, out, cases, reference, rows, oat_metrics(study))
    print(f"study {study['name']}: {out}/summary.md" + (f" — INCOMPLETE, {len(failed)} runs did not complete"
                                                        if failed else ""))
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
