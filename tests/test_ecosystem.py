"""The ecosystem's conventions: a clean `snakemake --lint`, a conda environment with the lock's
pins, provenance and CF attributes on every output of the smoke study, the notebook loader and
`silostudy status`."""
import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import xarray as xr

import silostudy
from silostudy.cli import main
from silostudy.provenance import cf_problems, sha256_file
from workflowcopy import ROOT, SNAKEMAKE

sys.path.insert(0, str(ROOT / "workflow" / "envs"))
from from_lock import pins  # noqa: E402


@pytest.mark.parametrize("config", ["config", "smoke", "paper", "reproduce", "tradeoff",
                                    "crosscheck"])
def test_snakemake_lint_is_clean(config):
    res = subprocess.run(SNAKEMAKE + ["--lint", "--configfile", f"config/{config}.yaml"],
                         cwd=ROOT, capture_output=True, text=True, timeout=300)
    assert res.returncode == 0, res.stderr[-2000:]
    assert "Lints for" not in res.stdout + res.stderr, (res.stdout + res.stderr)[-3000:]


def test_conda_environment_has_the_pins_of_the_lock():
    env = (ROOT / "workflow/envs/silostudy.yaml").read_text()
    listed = [line.strip()[2:] for line in env.splitlines() if line.strip().startswith("- ")
              and "==" in line]
    assert sorted(listed) == sorted(f"{n}=={v}" for n, v in pins(ROOT / "environment.lock"))
    assert "- python=3.11" in env
    for rules in (ROOT / "workflow/rules").glob("*.smk"):
        text = rules.read_text()
        # every rule with a command names the environment
        assert text.count("    conda:") >= text.count("    shell:") + text.count("    script:")


@pytest.mark.slow
def test_every_output_of_the_smoke_study_has_provenance_and_cf_attributes(smoke_study):
    outputs = sorted((smoke_study / "results/smoke").rglob("*.nc"))
    assert len(outputs) > 30
    for path in outputs:
        ds = xr.open_dataset(path)
        assert cf_problems(ds) == [], (path, cf_problems(ds))
        a = ds.attrs
        assert a["git_commit"] == "unknown" or len(a["git_commit"]) == 40, path
        assert a["study"] == "smoke" and len(a["physics_hash"]) == 16, path
        assert "config_files" in a and "config_sha256" in a, path
        for cfg, sha in zip(json.loads(a["config_files"]), json.loads(a["config_sha256"])):
            assert sha == sha256_file(smoke_study / cfg), path
        ds.close()
    flow = xr.open_dataset(smoke_study / "results/smoke/tables/flowrate.nc")
    inputs = json.loads(flow.attrs["inputs"])
    assert len(inputs) == 8 and all(i["path"].endswith("discharge.nc") for i in inputs)
    first = inputs[0]
    assert first["sha256"] == sha256_file(smoke_study / first["path"])
    run = xr.open_dataset(smoke_study / first["path"])
    assert json.loads(run.attrs["inputs"])[0]["path"].endswith(".nc")    # its fill


@pytest.mark.slow
def test_open_study_addresses_tables_and_runs(smoke_study):
    tree = silostudy.open_study(smoke_study / "results/smoke")
    assert tree["tables/flowrate"].ds.Q.dims == ("D", "f")
    run = tree["runs/D26mm/f1Hz/r0"].ds
    assert run.attrs["orifice_diameter"] == pytest.approx(0.026) and run.attrs["seed"] == 1
    assert set(tree["tables"].children) >= {"flowrate", "fits", "contrasts", "findings"}


@pytest.mark.slow
def test_status_names_done_running_failed_and_missing(smoke_study, tmp_path, capsys):
    import shutil
    study = tmp_path / "smoke"
    shutil.copytree(smoke_study / "results/smoke/runs", study / "runs")
    runs = sorted((study / "runs").glob("*/plain/*"))
    (runs[0] / "discharge.nc").rename(runs[0] / "discharge.failed.nc")
    failed = xr.load_dataset(runs[0] / "discharge.failed.nc")
    failed.attrs["failure"] = "overlap of 6% of a grain diameter at t = 0.1 s"
    failed.to_netcdf(runs[0] / "discharge.failed.nc")
    (runs[1] / "discharge.nc").rename(runs[1] / "checkpoint.npz")
    shutil.rmtree(runs[2])
    assert main(["status", str(study), "--config", str(smoke_study / "config/smoke.yaml")]) == 0
    out = capsys.readouterr().out
    assert "5 done, 1 running (checkpoint present), 1 failed, 1 missing" in out
    assert "FAILED" in out and "overlap of 6%" in out
    assert "core-hours" in out


def test_status_of_a_folder_without_sweep_runs_says_so(tmp_path, capsys):
    """A trade-study folder (runs under sims/) is not read as an empty sweep."""
    from silostudy.cli import main
    (tmp_path / "tradeoff" / "sims").mkdir(parents=True)
    assert main(["status", str(tmp_path / "tradeoff")]) == 2
    assert "no sweep runs at" in capsys.readouterr().err
