"""The SLURM profile against a real SLURM: a single-node cluster with accounting on this machine,
the smoke study's simulations submitted through `snakemake --profile profiles/slurm`."""
import os
import signal
import subprocess
import time

import numpy as np
import pytest
import xarray as xr

import localslurm
from workflowcopy import SNAKEMAKE, require_system, workdir

TARGET = "results/smoke/tables/flowrate.nc"
TIMEOUT = 900  # s; Snakemake ignores SIGTERM while it waits on jobs, so it is killed outright


def run_killable(cmd, cwd, env, timeout):
    proc = subprocess.Popen(cmd, cwd=cwd, env=env, stdout=subprocess.PIPE,
                            stderr=subprocess.STDOUT, text=True, start_new_session=True)
    try:
        out, _ = proc.communicate(timeout=timeout)
    except subprocess.TimeoutExpired:
        os.killpg(proc.pid, signal.SIGKILL)
        out, _ = proc.communicate()
        pytest.fail(f"snakemake through SLURM still running after {timeout} s:\n{out[-4000:]}")
    return proc.returncode, out


@pytest.fixture(scope="module")
def cluster(tmp_path_factory):
    require_system(localslurm.COMMANDS)
    t0 = time.monotonic()
    with localslurm.LocalSlurm(tmp_path_factory.mktemp("slurm")) as c:
        print(f"SLURM up in {time.monotonic() - t0:.1f} s")
        yield c


def through_slurm(cluster, wd, target, *extra):
    """`snakemake --profile profiles/slurm` on this cluster; returns the output."""
    t0 = time.monotonic()
    rc, out = run_killable(
        SNAKEMAKE + ["--profile", "profiles/slurm", "--configfile", "config/smoke.yaml",
                     "--default-resources", "slurm_partition=debug",
                     f"slurm_account={localslurm.ACCOUNT}", "mem_mb=1000", "runtime=30",
                     "--slurm-init-seconds-before-status-checks", "2",
                     "--latency-wait", "5", *extra, target],
        wd, cluster.env, TIMEOUT)
    assert rc == 0, out[-4000:] + cluster.logs()
    print(f"{target} through SLURM in {time.monotonic() - t0:.0f} s")
    return out


@pytest.mark.slow
def test_smoke_study_through_real_slurm_equals_local_run(smoke_study, cluster, tmp_path):
    wd = workdir(tmp_path / "workflow")
    before = {j["JobID"] for j in cluster.sacct()}
    out = through_slurm(cluster, wd, TARGET)
    jobs = [j for j in cluster.sacct() if j["JobID"] not in before]

    # every simulation went through sbatch: one fill and one job per (D, f), all completed
    runs = sorted(wd.glob("results/smoke/runs/*/*/*/discharge.nc"))
    assert len(runs) == 8
    assert len(jobs) == 1 + len(runs), jobs
    assert all(j["State"] == "COMPLETED" and j["ExitCode"] == "0:0" for j in jobs), jobs
    assert "Submitted" in out or "submitted" in out

    # the outputs equal those of the local run, bit for bit (same thread count, same code)
    for path in runs:
        local = xr.open_dataset(smoke_study / path.relative_to(wd))
        remote = xr.open_dataset(path)
        for name in ("discharged_mass", "time"):
            np.testing.assert_array_equal(remote[name].values, local[name].values)
        assert remote.attrs["status"] == local.attrs["status"]
    local = xr.open_dataset(smoke_study / TARGET)
    remote = xr.open_dataset(wd / TARGET)
    np.testing.assert_array_equal(remote.Q.values, local.Q.values)
    np.testing.assert_array_equal(remote.Q_ci95.values, local.Q_ci95.values)


@pytest.mark.slow
def test_squeue_status_for_clusters_without_accounting(cluster, tmp_path):
    """The profile's documented fallback, `slurm-status-command: squeue`, also sees jobs end."""
    wd = workdir(tmp_path / "workflow")
    before = {j["JobID"] for j in cluster.sacct()}
    through_slurm(cluster, wd, "all", "--until", "fill", "--slurm-status-command", "squeue")
    assert len(list(wd.glob("results/smoke/fill/*/seed1.nc"))) == 1
    assert not list(wd.glob("results/smoke/runs/*"))   # --until fill: nothing after it
    jobs = [j for j in cluster.sacct() if j["JobID"] not in before]
    assert len(jobs) == 1 and jobs[0]["State"] == "COMPLETED", jobs
