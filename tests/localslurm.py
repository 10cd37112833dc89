"""A throw-away single-node SLURM cluster for the tests: munge, MariaDB, slurmdbd, slurmctld, slurmd.

Everything lives in one temporary folder (keys, configs, state, logs, the database); the daemons
run on loopback ports chosen at start and are killed on stop. Accounting goes through slurmdbd
into MariaDB so that `sacct` can list the jobs afterwards, as on a real cluster. Needs the Debian
packages in SYSTEM_PACKAGES (`.ci/run` installs them via tests/system_packages.sh) and root.
"""
from __future__ import annotations

import os
import pwd
import shutil
import signal
import socket
import subprocess
import time
from pathlib import Path

SYSTEM_PACKAGES = ("slurm-wlm", "slurmdbd", "munge", "mariadb-server")
COMMANDS = ("munged", "mungekey", "mariadbd", "mariadb-install-db", "mariadb", "slurmdbd",
            "slurmctld", "slurmd", "sbatch", "sacct", "sacctmgr", "sinfo", "squeue")
CLUSTER = "silostudy"
ACCOUNT = "physics"


def missing_commands() -> list[str]:
    return [c for c in COMMANDS if shutil.which(c) is None]


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


class ClusterError(RuntimeError):
    pass


class LocalSlurm:
    """Start with `with LocalSlurm(folder) as cluster:`; `cluster.env` is the clients' environment."""

    def __init__(self, folder: Path, cpus: int | None = None, memory_mb: int = 4000):
        self.dir = Path(folder)
        self.cpus = cpus or os.cpu_count() or 1
        self.memory_mb = memory_mb
        self.node = socket.gethostname().split(".")[0]
        self.procs: list[tuple[str, subprocess.Popen]] = []
        self.ports = {k: _free_port() for k in ("db", "dbd", "ctld", "slurmd")}
        self.munge_socket = self.dir / "munge" / "munge.socket"
        self.conf = self.dir / "etc" / "slurm.conf"
        # The clients find the config through $SLURM_CONF. The SLURM executor's job step drops
        # every SLURM_* variable before it calls srun (it means the allocation's defaults), which
        # on a real cluster is harmless because slurm.conf sits at its compiled-in path; here the
        # clients on PATH are small wrappers that set SLURM_CONF again.
        self.bin = self.dir / "bin"
        self.env = dict(os.environ, SLURM_CONF=str(self.conf),
                        PATH=f"{self.bin}{os.pathsep}{os.environ.get('PATH', '')}")

    # -- lifecycle --------------------------------------------------------------------------
    def __enter__(self) -> "LocalSlurm":
        try:
            self.start()
        except BaseException:
            self.stop()
            raise
        return self

    def __exit__(self, *exc) -> None:
        self.stop()

    def start(self, timeout: float = 90.0) -> None:
        for sub in ("etc", "munge", "db", "state", "spool", "log", "run", "bin"):
            (self.dir / sub).mkdir(parents=True, exist_ok=True)
        self._write_client_wrappers()
        self._start_munge()
        self._start_mariadb(timeout)
        self._write_configs()
        # slurmdbd reads slurmdbd.conf beside $SLURM_CONF
        self._spawn("slurmdbd", ["slurmdbd", "-D"])
        self._wait(lambda: self._ok(["sacctmgr", "-n", "list", "cluster"]), timeout, "slurmdbd")
        self._run(["sacctmgr", "-i", "add", "cluster", CLUSTER])
        # an account with the calling user in it, as the SLURM executor plugin looks one up
        self._run(["sacctmgr", "-i", "add", "account", ACCOUNT, f"cluster={CLUSTER}"])
        self._run(["sacctmgr", "-i", "add", "user", pwd.getpwuid(os.getuid()).pw_name,
                   f"account={ACCOUNT}", f"cluster={CLUSTER}"])
        self._spawn("slurmctld", ["slurmctld", "-D", "-i", "-f", str(self.conf)])
        self._wait(lambda: self._ok(["scontrol", "ping"]), timeout, "slurmctld")
        self._spawn("slurmd", ["slurmd", "-D", "-N", self.node, "-f", str(self.conf)])
        self._wait(self._node_idle, timeout, "slurmd (node idle)")

    def stop(self) -> None:
        for name, proc in reversed(self.procs):
            if proc.poll() is None:
                proc.send_signal(signal.SIGTERM)
                try:
                    proc.wait(10)
                except subprocess.TimeoutExpired:
                    proc.kill()
                    proc.wait(5)
        self.procs.clear()

    # -- queries ----------------------------------------------------------------------------
    def sacct(self) -> list[dict[str, str]]:
        """Every job the accounting database knows: JobID, JobName, State, ExitCode."""
        fields = ["JobID", "JobName", "State", "ExitCode"]
        out = self._run(["sacct", "-a", "-X", "-n", "-P", "-S", "2000-01-01",
                         "--format=" + ",".join(fields)])
        return [dict(zip(fields, line.split("|"))) for line in out.splitlines() if line]

    def logs(self) -> str:
        """The tails of every daemon log, for an assertion message."""
        parts = []
        for path in sorted((self.dir / "log").glob("*")):
            parts.append(f"--- {path.name}\n" + path.read_text(errors="replace")[-2000:])
        return "\n".join(parts)

    # -- internals --------------------------------------------------------------------------
    def _start_munge(self) -> None:
        key = self.dir / "etc" / "munge.key"
        self._run(["mungekey", "--create", "--keyfile", str(key), "--force"])
        key.chmod(0o400)
        self._spawn("munged", ["munged", "--foreground", "--force", f"--key-file={key}",
                               f"--socket={self.munge_socket}",
                               f"--pid-file={self.dir / 'run/munged.pid'}",
                               f"--log-file={self.dir / 'log/munged.log'}",
                               f"--seed-file={self.dir / 'run/munged.seed'}"])
        self._wait(self.munge_socket.exists, 30, "munged")

    def _start_mariadb(self, timeout: float) -> None:
        data = self.dir / "db"
        self._run(["mariadb-install-db", "--no-defaults", f"--datadir={data}", "--user=root",
                   "--auth-root-authentication-method=normal", "--skip-test-db"])
        sock = self.dir / "run" / "mysqld.sock"
        self._spawn("mariadbd", ["mariadbd", "--no-defaults", f"--datadir={data}", "--user=root",
                                 f"--socket={sock}", f"--port={self.ports['db']}",
                                 "--bind-address=127.0.0.1", "--skip-name-resolve",
                                 f"--pid-file={self.dir / 'run/mysqld.pid'}",
                                 f"--log-error={self.dir / 'log/mariadb.log'}",
                                 "--innodb-buffer-pool-size=64M"])
        sql = ["mariadb", "--no-defaults", f"--socket={sock}", "-uroot"]
        self._wait(lambda: self._ok(sql + ["-e", "select 1"]), timeout, "mariadbd")
        self._run(sql + ["-e", "CREATE USER 'slurm'@'127.0.0.1' IDENTIFIED BY 'slurm'; "
                         "GRANT ALL ON *.* TO 'slurm'@'127.0.0.1'; FLUSH PRIVILEGES;"])

    def _write_configs(self) -> None:
        d, p = self.dir, self.ports
        auth = f"AuthType=auth/munge\nAuthInfo=socket={self.munge_socket}\n"
        dbd = d / "etc" / "slurmdbd.conf"
        dbd.write_text(
            auth + f"DbdHost=localhost\nDbdPort={p['dbd']}\nSlurmUser=root\n"
            f"StorageType=accounting_storage/mysql\nStorageHost=127.0.0.1\n"
            f"StoragePort={p['db']}\nStorageUser=slurm\nStoragePass=slurm\n"
            f"StorageLoc=slurm_acct_db\nPidFile={d / 'run/slurmdbd.pid'}\n"
            f"LogFile={d / 'log/slurmdbd.log'}\n")
        dbd.chmod(0o600)
        self.conf.write_text(
            auth + f"ClusterName={CLUSTER}\nSlurmctldHost={self.node}(127.0.0.1)\n"
            f"SlurmctldPort={p['ctld']}\nSlurmdPort={p['slurmd']}\nSlurmUser=root\n"
            f"SlurmdUser=root\nCredType=cred/munge\n"
            f"StateSaveLocation={d / 'state'}\nSlurmdSpoolDir={d / 'spool'}\n"
            f"SlurmctldPidFile={d / 'run/slurmctld.pid'}\nSlurmdPidFile={d / 'run/slurmd.pid'}\n"
            f"SlurmctldLogFile={d / 'log/slurmctld.log'}\nSlurmdLogFile={d / 'log/slurmd.log'}\n"
            "ProctrackType=proctrack/linuxproc\nTaskPlugin=task/none\nMpiDefault=none\n"
            "SelectType=select/cons_tres\nSelectTypeParameters=CR_Core_Memory\n"
            "ReturnToService=2\nSchedulerType=sched/backfill\n"
            "SchedulerParameters=sched_interval=1\nMessageTimeout=30\n"
            f"AccountingStorageType=accounting_storage/slurmdbd\n"
            f"AccountingStorageHost=localhost\nAccountingStoragePort={p['dbd']}\n"
            # the munge socket for connections to slurmdbd (AuthInfo covers the others)
            f"AccountingStoragePass={self.munge_socket}\n"
            "JobAcctGatherType=jobacct_gather/none\nJobCompType=jobcomp/none\n"
            f"NodeName={self.node} NodeAddr=127.0.0.1 CPUs={self.cpus} "
            f"RealMemory={self.memory_mb} State=UNKNOWN\n"
            f"PartitionName=debug Nodes={self.node} Default=YES MaxTime=INFINITE State=UP\n")

    def _write_client_wrappers(self) -> None:
        for name in ("srun", "sbatch", "squeue", "sacct", "scancel", "scontrol", "sinfo"):
            real = shutil.which(name)
            if real is None:
                continue
            wrapper = self.bin / name
            wrapper.write_text(f'#!/bin/sh\nSLURM_CONF="{self.conf}" exec {real} "$@"\n')
            wrapper.chmod(0o755)

    def _spawn(self, name: str, cmd: list[str]) -> None:
        out = open(self.dir / "log" / f"{name}.stdout", "w")
        proc = subprocess.Popen(cmd, env=self.env, stdout=out, stderr=subprocess.STDOUT,
                                start_new_session=True)
        self.procs.append((name, proc))

    def _run(self, cmd: list[str]) -> str:
        res = subprocess.run(cmd, env=self.env, capture_output=True, text=True, timeout=60)
        if res.returncode != 0:
            raise ClusterError(f"{' '.join(cmd)} failed ({res.returncode}): "
                               f"{res.stderr.strip()[-1500:]}\n{self.logs()}")
        return res.stdout

    def _ok(self, cmd: list[str]) -> bool:
        try:
            return subprocess.run(cmd, env=self.env, capture_output=True,
                                  timeout=20).returncode == 0
        except subprocess.TimeoutExpired:
            return False

    def _node_idle(self) -> bool:
        res = subprocess.run(["sinfo", "-h", "-N", "-o", "%t"], env=self.env,
                             capture_output=True, text=True, timeout=20)
        return res.returncode == 0 and res.stdout.strip() == "idle"

    def _wait(self, ready, timeout: float, what: str) -> None:
        t0 = time.monotonic()
        while time.monotonic() - t0 < timeout:
            for name, proc in self.procs:
                if proc.poll() is not None:
                    raise ClusterError(f"{name} exited with {proc.returncode} while waiting for "
                                       f"{what}\n{self.logs()}")
            if ready():
                return
            time.sleep(0.5)
        raise ClusterError(f"{what} not ready after {timeout:.0f} s\n{self.logs()}")
