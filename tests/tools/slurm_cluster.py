"""A throwaway single-node Slurm cluster on loopback for tests: munged, slurmctld and slurmd from
Debian's munge and slurm-wlm, started as root from a slurm.conf generated in a temporary folder
(own munge key and socket, own ports, own state and spool folders; nothing under /etc is read or
written). Clients reach it through SLURM_CONF in `environment()`.

  with SlurmCluster() as cluster:      # raises ClusterUnavailable(reason) where it cannot start
      subprocess.run(["sbatch", ...], env=cluster.environment())
"""
import os
import shutil
import signal
import socket
import subprocess
import tempfile
import time

DAEMONS = ("munged", "mungekey", "slurmctld", "slurmd", "sbatch", "srun", "scontrol", "sinfo")
SBIN = ("/usr/sbin", "/usr/bin")


class ClusterUnavailable(Exception):
    pass


def free_port():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def program(name):
    found = shutil.which(name, path=os.pathsep.join([*SBIN, os.environ.get("PATH", "")]))
    if not found:
        raise ClusterUnavailable(f"{name} not found (apt-get install slurm-wlm munge)")
    return found


def real_memory_mb():
    with open("/proc/meminfo") as f:
        for line in f:
            if line.startswith("MemTotal:"):
                return int(line.split()[1]) // 1024 - 512
    return 1000


class SlurmCluster:
    def __init__(self, kill_wait=3):
        self.kill_wait = kill_wait
        self.dir = None
        self.children = []
        self.logs = []

    def __enter__(self):
        if os.geteuid() != 0:
            raise ClusterUnavailable("not root: slurmd must run as root to start jobs as their user")
        for name in DAEMONS:
            program(name)
        self.dir = tempfile.mkdtemp(prefix="angio-slurm-")
        os.chmod(self.dir, 0o755)  # munged refuses a world-writable socket folder
        try:
            self._start()
        except BaseException:
            self.__exit__(None, None, None)
            raise
        return self

    def path(self, name):
        return os.path.join(self.dir, name)

    def _start(self):
        key = self.path("munge.key")
        self._check([program("mungekey"), "--create", "--keyfile", key], "mungekey")
        os.chmod(key, 0o600)
        self.munge_socket = self.path("munge.socket")
        self._check([program("munged"), "--force", "--socket", self.munge_socket, "--key-file", key,
                     "--log-file", self.path("munged.log"), "--pid-file", self.path("munged.pid"),
                     "--seed-file", self.path("munged.seed")], "munged")
        self.host = socket.gethostname().split(".")[0]
        for folder in ("ctld", "spool"):
            os.makedirs(self.path(folder))
        conf = f"""ClusterName=angiotest
SlurmctldHost={self.host}(127.0.0.1)
SlurmctldPort={free_port()}
SlurmdPort={free_port()}
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
CredType=cred/munge
AuthInfo=socket={self.munge_socket},cred_expire=10
StateSaveLocation={self.path("ctld")}
SlurmdSpoolDir={self.path("spool")}
SlurmctldPidFile={self.path("slurmctld.pid")}
SlurmdPidFile={self.path("slurmd.pid")}
SlurmctldLogFile={self.path("slurmctld.log")}
SlurmdLogFile={self.path("slurmd.log")}
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SchedulerType=sched/builtin
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
JobCompType=jobcomp/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
MpiDefault=none
ReturnToService=2
KillWait={self.kill_wait}
MinJobAge=3600
InactiveLimit=0
NodeName={self.host} NodeAddr=127.0.0.1 CPUs={os.cpu_count()} RealMemory={real_memory_mb()} State=UNKNOWN
PartitionName=debug Nodes={self.host} Default=YES MaxTime=INFINITE State=UP
"""
        self.conf = self.path("slurm.conf")
        with open(self.conf, "w") as f:
            f.write(conf)
        env = self.environment()
        self._daemon([program("slurmctld"), "-D", "-i", "-f", self.conf], env, "slurmctld")
        self._daemon([program("slurmd"), "-D", "-f", self.conf, "-N", self.host], env, "slurmd")
        deadline = time.monotonic() + 30
        while time.monotonic() < deadline:
            for child, name in self.children:
                if child.poll() is not None:
                    raise ClusterUnavailable(f"{name} exited with {child.returncode}: {self.log_tail(name)}")
            state = subprocess.run([program("sinfo"), "-h", "-o", "%t"], env=env, capture_output=True, text=True)
            if state.returncode == 0 and state.stdout.strip() in ("idle", "mix", "alloc"):
                return
            time.sleep(0.5)
        raise ClusterUnavailable(f"the node did not become idle in 30 s (sinfo: {state.stdout.strip()} "
                                 f"{state.stderr.strip()}); slurmd log: {self.log_tail('slurmd')}")

    def log_tail(self, name, lines=5):
        try:
            with open(self.path(f"{name}.log")) as f:
                return " | ".join(f.read().splitlines()[-lines:])
        except OSError:
            return "(no log)"

    def _check(self, command, name):
        result = subprocess.run(command, capture_output=True, text=True)
        if result.returncode != 0:
            raise ClusterUnavailable(f"{name} failed: {result.stderr.strip() or result.stdout.strip()}")

    def _daemon(self, command, env, name):
        out = open(self.path(f"{name}.out"), "w")
        self.logs.append(out)
        self.children.append((subprocess.Popen(command, env=env, stdout=out, stderr=subprocess.STDOUT,
                                               start_new_session=True), name))

    def environment(self, base=None):
        env = dict(base if base is not None else os.environ)
        env["SLURM_CONF"] = self.conf
        env["PATH"] = os.pathsep.join([*SBIN, env.get("PATH", "")])
        return env

    def __exit__(self, *exc):
        if self.dir and os.path.exists(self.path("slurm.conf")) and shutil.which("scancel", path="/usr/bin"):
            subprocess.run(["/usr/bin/scancel", "--full", "-u", "root"], env=self.environment(), capture_output=True)
        for child, _ in reversed(self.children):
            if child.poll() is None:
                child.send_signal(signal.SIGTERM)
                try:
                    child.wait(10)
                except subprocess.TimeoutExpired:
                    child.kill()
                    child.wait()
        for log in self.logs:
            log.close()
        pid = self.path("munged.pid") if self.dir else None
        if pid and os.path.exists(pid):
            try:
                with open(pid) as f:
                    munged = int(f.read().strip())
                os.kill(munged, signal.SIGTERM)
                for _ in range(100):  # it writes its seed file as it exits: wait before removing the folder
                    os.kill(munged, 0)
                    time.sleep(0.05)
            except (OSError, ValueError):
                pass
        if self.dir and not os.environ.get("ANGIO_KEEP_SLURM_DIR"):
            shutil.rmtree(self.dir, ignore_errors=True)
        return False
