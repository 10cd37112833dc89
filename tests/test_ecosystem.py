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
    shutil.copytree(smoke_study / "results/smoke/benchmarks", study / "benchmarks")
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
    # the 5 done runs' discharges and CG, from the smoke run's own benchmark files
    assert "at this study's own pace (the jobs of 5 finished runs took" in out


def test_status_of_a_folder_without_runs_says_so(tmp_path, capsys):
    from silostudy.cli import main
    (tmp_path / "crosscheck").mkdir(parents=True)
    assert main(["status", str(tmp_path / "crosscheck")]) == 2
    assert "no sweep runs at" in capsys.readouterr().err


def _trade_config(seeds: list, cases: list, max_replicates: int) -> dict:
    """A small trade-study config: 150 grains, one dt_fraction ladder of two rungs, pilot 2."""
    return {"study": "tradeoff",
            "base": {"study": "tradeoff",
                     "material": {"youngs_modulus": 5e6, "poisson_ratio": 0.3,
                                  "restitution": 0.9, "friction": 0.5, "density": 2655.0},
                     "grains": {"diameter": 5.8e-3, "count": 150},
                     "silo": {"radius": 0.017, "height": 0.1}, "time_step": 3e-5,
                     "fill": {"seeds": seeds}, "discharge": {"duration": 0.4}},
            "cases": cases,
            "replicates": {"pilot": 2, "max": max_replicates, "budget_core_hours": 1.0},
            "levers": {"dt_fraction": {"rungs": [0.02, 0.2], "reference": 0.02}}}


def test_status_of_a_trade_study_reads_its_sims(tmp_path, capsys):
    """Runs under sims/<simulation>/<case>/seed<k>/: done, running, went bad (a result, not a
    failure) and, with the config, the planned runs that have not started, with their cost."""
    import yaml

    from silostudy.cli import main
    from silostudy.silo.unstable import write_marker
    config = _trade_config(seeds=[4, 5, 6], cases=[[0.022, 0.5]], max_replicates=3)
    (tmp_path / "tradeoff.yaml").write_text(yaml.safe_dump(config))
    root = tmp_path / "tradeoff"
    run = root / "sims/dt_fraction-0.02/D22mm_f0.5Hz"
    (run / "seed4").mkdir(parents=True)
    xr.Dataset({"mass": ("t", [0.0, 1.0])}).to_netcdf(run / "seed4/discharge.nc")
    (run / "seed5").mkdir()
    (run / "seed5/checkpoint.npz").write_bytes(b"")
    (root / "sims/dt_fraction-0.2/D22mm_f0.5Hz/seed5").mkdir(parents=True)   # a job just started
    bad = root / "sims/dt_fraction-0.2/D22mm_f0.5Hz/seed4"
    bad.mkdir(parents=True)
    write_marker(bad / "discharge.nc", "fill: overlap of 9% of a grain diameter")
    assert main(["status", str(root)]) == 0
    out = capsys.readouterr().out
    assert "1 done, 1 running (checkpoint present), 0 failed, 1 missing, 1 went bad" in out
    assert "dt_fraction-0.2, D22mm_f0.5Hz, seed 4: fill: overlap of 9%" in out
    # the pilot (2 fills) of both rungs: dt_fraction-0.2 seed 5 has not started
    assert main(["status", str(root), "--config", str(tmp_path / "tradeoff.yaml")]) == 0
    out = capsys.readouterr().out
    assert "1 missing" in out and "missing  dt_fraction-0.2, D22mm_f0.5Hz, seed 5" in out
    hours = float(out.split("estimated remaining: ")[1].split()[0])
    # the plan, once written, decides: 3 fills of the reference rung
    (root / "plan.yaml").write_text(yaml.safe_dump({"dt_fraction-0.02": 3, "dt_fraction-0.2": 2}))
    assert main(["status", str(root), "--config", str(tmp_path / "tradeoff.yaml")]) == 0
    out = capsys.readouterr().out
    assert "2 missing" in out and "missing  dt_fraction-0.02, D22mm_f0.5Hz, seed 6" in out
    assert float(out.split("estimated remaining: ")[1].split()[0]) > hours


def test_status_paces_the_rest_by_the_jobs_that_have_finished(tmp_path, capsys):
    """With benchmark files of the finished jobs, the remaining core-hours are also given at the
    study's own pace: the seconds of a finished run's discharge, its CG and its share of the
    fill (one of the cases the fill serves) over the runs' estimate."""
    import yaml

    from silostudy.cli import main
    from silostudy.cost import run_core_seconds
    from silostudy.silo.config import study_from_dict
    from silostudy.study import study_status
    from silostudy.tradeoff import simulations
    config = _trade_config(seeds=[4, 5], cases=[[0.022, 0.5], [0.022, 1.0]],
                           max_replicates=2)
    cfg = tmp_path / "tradeoff.yaml"
    cfg.write_text(yaml.safe_dump(config))
    sims, _ = simulations(config["base"], config["levers"])
    estimate = {sim: run_core_seconds(s.count, s.duration, s.time_step)
                for sim, s in ((k, study_from_dict(dict(d))) for k, d in sims.items())}
    root = tmp_path / "tradeoff"
    bench = root / "benchmarks"
    bench.mkdir(parents=True)
    (root / "sims").mkdir()
    assert study_status(root, cfg).pace is None              # nothing has finished
    header = "s\th:m:s\tmax_rss\tcpu_time\n"
    for sim in ("dt_fraction-0.02", "dt_fraction-0.2"):     # seed 4 of both rungs, one case
        run = root / f"sims/{sim}/D22mm_f0.5Hz/seed4"
        run.mkdir(parents=True)
        xr.Dataset({"mass": ("t", [0.0, 1.0])}).to_netcdf(run / "discharge.nc")
        # its fill (half of it: two cases), discharge and CG took 1.5x, 1x and 0.5x the run's
        # estimate: 2.25x in all
        for job, share in (("fill", 1.5), ("discharge", 1.0), ("cg", 0.5)):
            name = {"fill": f"fill-{sim}-seed4", "discharge": f"discharge-{sim}-D22mm_f0.5Hz-seed4",
                    "cg": f"cg-{sim}-w1-D22mm_f0.5Hz-seed4"}[job]
            (bench / f"{name}.tsv").write_text(header + f"{share * estimate[sim]}\t0\t1\t1\n")
    (bench / "cg-another_study-w1-D22mm_f0.5Hz-seed4.tsv").write_text(header + "1e6\t0\t1\t1\n")
    (bench / "discharge-dt_fraction-0.2-D22mm_f0.5Hz-seed5.tsv").write_text("")  # being written
    st = study_status(root, cfg)
    assert st.pace == pytest.approx(2.25) and st.paced_runs == 2
    left = 3 * sum(estimate.values()) / 3600.0     # per rung: seed 5 at both f, seed 4 at 1 Hz
    assert st.remaining_core_hours == pytest.approx(left)
    assert main(["status", str(root), "--config", str(cfg)]) == 0
    out = capsys.readouterr().out
    assert "the jobs of 2 finished runs took 2.25x their estimate" in out
    assert f"{2.25 * left:.3g} core-hours, ~{2.25 * left / 2:.2g} h on two cores" in out
