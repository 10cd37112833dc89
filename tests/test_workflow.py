"""Rule-level tests: the smoke study through `snakemake` end to end, and config validation."""
import re
import subprocess

import numpy as np
import pytest
import xarray as xr
import yaml

from workflowcopy import SNAKEMAKE, workdir


@pytest.mark.slow
def test_smoke_study_tables_have_dims_and_units(smoke_study):
    flow = xr.open_dataset(smoke_study / "results/smoke/tables/flowrate.nc")
    assert flow.Q.dims == ("D", "f")
    assert flow.sizes == {"D": 4, "f": 2, "replicate": 1}   # Q_run: one fill
    assert flow.Q.attrs["units"] == "kg s-1" and flow.D.attrs["units"] == "m"
    assert flow.f.attrs["units"] == "Hz"
    # the largest orifice flows at every f, and faster than the smallest wherever that one flowed
    big, small = flow.Q.isel(D=-1).values, flow.Q.isel(D=0).values
    assert np.all(np.isfinite(big))
    assert np.all(big[np.isfinite(small)] > small[np.isfinite(small)])
    fits = xr.open_dataset(smoke_study / "results/smoke/tables/fits.nc")
    for v in ("C", "alpha1", "alpha2", "Dmin", "Dmin_at_f0", "fit_status", "covariance"):
        assert v in fits
    assert fits.Dmin.attrs["units"] == "m"


@pytest.mark.slow
def test_smoke_summary_is_the_tables_numbers_with_their_intervals(smoke_study):
    """tables/summary.md (the README's block) is summary_markdown of the study's own tables:
    every flowing Q in g/s with its half-width, every clog, every claim's verdict."""
    from silostudy.reduce.findings import CLOG_MAJORITY
    from silostudy.reduce.summary import summary_markdown
    tables = smoke_study / "results/smoke/tables"
    flow, fits, findings = (xr.load_dataset(tables / f"{t}.nc")
                            for t in ("flowrate", "fits", "findings"))
    text = (tables / "summary.md").read_text()
    assert text == summary_markdown(flow, fits, findings)
    d = flow.attrs["grain_diameter"]
    rows = {line.split("|")[1].strip(): line.split("|")[2:-1] for line in text.splitlines()
            if line.startswith("| ") and " mm (" in line}
    assert len(rows) == flow.sizes["D"]
    for D in flow.D.values:
        cells = rows[f"{D * 1e3:g} mm ({D / d:.2f} d)"]
        for j, f in enumerate(flow.f.values):
            c = flow.sel(D=D, f=f)
            if float(c.clogged_fraction) > CLOG_MAJORITY:
                assert "clogged for good" in cells[j]
            elif np.isfinite(float(c.Q)):
                q, h = 1e3 * float(c.Q), 1e3 * float(c.Q_ci95)
                assert cells[j].strip() == f"{q:.1f} +- {h:.1f}", (D, f, cells[j])
            else:
                assert cells[j].strip() == "-"
    for claim, verdict in zip(findings.claim.values, findings.verdict.values):
        line = next(l for l in text.splitlines() if l.startswith(f"| {int(claim)}. "))
        # five cells: a pipe inside one (claim 6's |P_z|) is escaped
        cells = re.split(r"(?<!\\)\|", line)[1:-1]
        assert len(cells) == 5 and cells[-1].strip().startswith(str(verdict)), line


@pytest.mark.slow
def test_smoke_coarse_graining_tables_and_mass_flux_check(smoke_study):
    table = xr.open_dataset(smoke_study / "results/smoke/tables/kinetic_pressure.nc")
    assert table.kinetic_pressure.dims == ("D", "f")
    assert table.kinetic_pressure.attrs["units"] == "Pa"
    assert np.all(table.kinetic_pressure.values > 0)
    runs = sorted((smoke_study / "results/smoke/cg").glob("*/*/kinetic_pressure.nc"))
    assert len(runs) == 4
    for path in runs:
        kp = xr.open_dataset(path)
        # the paper's argument: the orifice flux of <P_z> is the flow rate from M(t), within its CI
        q_fields, ci = float(kp.flow_rate_from_fields), float(kp.flow_rate_from_fields_ci95)
        assert abs(q_fields - float(kp.flow_rate_from_mass)) < max(ci, 0.05 * q_fields), path
        fields = xr.open_dataset(path.parent / "cg_fields.nc")
        assert fields.volume_fraction.dims == ("time", "r", "z")
        assert fields.velocity_theta.attrs["units"] == "m s-1"
        orifice = xr.open_dataset(path.parent / "cg_orifice.nc")
        assert 0.0 in orifice.z.values and orifice.orifice_velocity_z.dims == ("r",)


@pytest.mark.slow
def test_smoke_study_figures_exist_and_are_not_empty(smoke_study):
    figs = sorted((smoke_study / "results/smoke/figures").iterdir())
    names = {p.name for p in figs}
    for n in ("fig2_discharged_mass", "fig3_flow_rate_vs_diameter", "fig4_normalised_flow_rate",
              "fig5_large_orifices", "fig6_volume_fraction", "fig7_velocity",
              "fig8_azimuthal_velocity", "fig9_orifice_profiles", "fig10_kinetic_pressure_maps",
              "fig11_kinetic_pressure_vs_f"):
        assert f"{n}.png" in names and f"{n}.pdf" in names
    assert all(p.stat().st_size > 5000 for p in figs)


@pytest.mark.slow
def test_smoke_study_movie_and_table_pages(smoke_study):
    study = smoke_study / "results/smoke"
    assert sorted(p.name for p in (study / "movies").iterdir()) == [
        "D26mm_f1Hz_r0.gif", "D26mm_f1Hz_r0.html"]
    assert sorted(p.name for p in (study / "tables").glob("*.html")) == [
        "contrasts.html", "findings.html", "fits.html", "flowrate.html", "kinetic_pressure.html",
        "precision.html"]
    assert "Hz" in (study / "tables/flowrate.html").read_text()


@pytest.mark.slow
def test_smoke_rules_have_logs_and_benchmarks(smoke_study):
    logs = list((smoke_study / "results/smoke/logs").glob("discharge-*.log"))
    assert len(list((smoke_study / "results/smoke/logs").glob("cg-*.log"))) == 4
    assert len(logs) == 8
    assert any("particle-steps/s" in p.read_text() for p in logs)
    assert len(list((smoke_study / "results/smoke/benchmarks").glob("discharge-*.tsv"))) == 8


@pytest.mark.slow
def test_editing_the_sweep_reruns_only_new_jobs(smoke_study):
    cfg = yaml.safe_load((smoke_study / "config/smoke.yaml").read_text())
    cfg["sweep"]["frequencies"] = [0.0, 0.5, 1.0]
    (smoke_study / "config/extended.yaml").write_text(yaml.safe_dump(cfg))
    res = subprocess.run(SNAKEMAKE + ["-n", "--configfile", "config/extended.yaml",
                                      "--quiet", "rules"], cwd=smoke_study, capture_output=True,
                         text=True, timeout=300)
    assert res.returncode == 0, res.stderr
    text = res.stdout + res.stderr
    # four new discharges (one per D at f = 0.5) and the reducers; no fill, no old discharge
    assert "discharge" in text and "fill" not in text.replace("fill-", "")
    counts = {l.split()[0]: l.split()[-1] for l in text.splitlines()
              if len(l.split()) == 2 and l.split()[-1].isdigit()}
    assert counts.get("discharge") == "4"


def test_a_new_discharge_protocol_reruns_the_discharges_but_not_the_fill(smoke_study):
    cfg = yaml.safe_load((smoke_study / "config/smoke.yaml").read_text())
    cfg["discharge"]["duration"] *= 1.1
    (smoke_study / "config/longer.yaml").write_text(yaml.safe_dump(cfg))
    res = subprocess.run(SNAKEMAKE + ["-n", "--configfile", "config/longer.yaml", "--quiet",
                                      "rules"], cwd=smoke_study, capture_output=True, text=True,
                         timeout=300)
    assert res.returncode == 0, res.stderr
    counts = {l.split()[0]: l.split()[-1] for l in (res.stdout + res.stderr).splitlines()
              if len(l.split()) == 2 and l.split()[-1].isdigit()}
    assert "fill" not in counts and "fill_config" not in counts
    runs = len(cfg["sweep"]["diameters"]) * len(cfg["sweep"]["frequencies"])
    assert int(counts.get("discharge", 0)) + int(counts.get("discharge_with_snapshots", 0)) == runs


@pytest.mark.slow
def test_changing_physics_gives_new_output_paths(smoke_study):
    cfg = yaml.safe_load((smoke_study / "config/smoke.yaml").read_text())
    cfg["material"]["friction"] = 0.4
    (smoke_study / "config/physics.yaml").write_text(yaml.safe_dump(cfg))
    res = subprocess.run(SNAKEMAKE + ["-n", "--configfile", "config/physics.yaml", "--quiet",
                                      "rules"], cwd=smoke_study, capture_output=True, text=True,
                         timeout=300)
    text = res.stdout + res.stderr
    counts = {l.split()[0]: l.split()[-1] for l in text.splitlines()
              if len(l.split()) == 2 and l.split()[-1].isdigit()}
    assert counts.get("fill") == "1"
    assert counts.get("discharge") == "4" and counts.get("discharge_with_snapshots") == "4"


@pytest.mark.parametrize("change, words", [
    (("sweep", "diameters", [-0.01, 0.02]), ["sweep", "diameters", "0"]),
    (("sweep", "frequencies", ["fast", 1.0]), ["frequencies", "number"]),
    (("material", "restitution", 1.5), ["restitution"]),
    (("time_step", None, 0.01), ["time_step", "collision time"]),
    (("movie", "runs", [[0.012, 0.0]]), ["movie.runs", "not a snapshot run"]),
])
def test_bad_config_stops_before_any_job(tmp_path, change, words):
    wd = workdir(tmp_path)
    cfg = yaml.safe_load((wd / "config/smoke.yaml").read_text())
    section, key, value = change
    if key is None:
        cfg[section] = value
    else:
        cfg[section][key] = value
    (wd / "config/bad.yaml").write_text(yaml.safe_dump(cfg))
    res = subprocess.run(SNAKEMAKE + ["-j1", "--configfile", "config/bad.yaml"], cwd=wd,
                         capture_output=True, text=True, timeout=300)
    assert res.returncode != 0
    for w in words:
        assert w in res.stderr, res.stderr[-2000:]
    assert not (wd / "results").exists()


def test_snakemake_exits_when_its_last_job_is_done(tmp_path):
    """The Snakefile cancels the job-rate limit's pending re-evaluation timers when the workflow
    ends: with an hour between re-evaluations Snakemake would otherwise wait that hour."""
    wd = workdir(tmp_path)
    res = subprocess.run(SNAKEMAKE + ["-j1", "--configfile", "config/smoke.yaml", "--until",
                                      "fill_config", "--max-jobs-per-timespan", "1000/1h"],
                         cwd=wd, capture_output=True, text=True, timeout=240)
    assert res.returncode == 0, res.stderr[-2000:]
    assert list((wd / "results/smoke/config").glob("fill-*.yaml"))
