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


@pytest.mark.slow
def test_smoke_study_through_real_slurm_equals_local_run(smoke_study, tmp_path):
    require_system(localslurm.COMMANDS)
    wd = workdir(tmp_path / "workflow")
    t0 = time.monotonic()
    with localslurm.LocalSlurm(tmp_path / "slurm") as cluster:
        startup = time.monotonic() - t0
        rc, out = run_killable(
            SNAKEMAKE + ["--profile", "profiles/slurm", "--configfile", "config/smoke.yaml",
                         "--default-resources", "slurm_partition=debug",
                         f"slurm_account={localslurm.ACCOUNT}", "mem_mb=1000", "runtime=30",
                         "--slurm-init-seconds-before-status-checks", "2",
                         "--latency-wait", "5", TARGET],
            wd, cluster.env, TIMEOUT)
        assert rc == 0, out[-4000:] + cluster.logs()
        jobs = cluster.sacct()
    print(f"SLURM up in {startup:.1f} s; study through SLURM in "
          f"{time.monotonic() - t0 - startup:.0f} s; {len(jobs)} jobs")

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
