"""The trade study (silostudy.tradeoff): rungs, shared simulations, paired errors with intervals,
the certified table, the plan within a budget, and a smoke version through `snakemake tradeoff`."""
import subprocess
from pathlib import Path

import numpy as np
import pytest
import xarray as xr
import yaml

from silostudy.reduce.intervals import FlowingRule
from silostudy.silo.config import study_from_dict
from silostudy.tradeoff import (certified_table, check_statistics_levers, fresh_core_seconds,
                                plan_replicates, profile_table, recorded_core_seconds, rung_doc,
                                run_values, simulations, statistics_rung, tradeoff_table)
from silostudy.validate import ConfigError
from workflowcopy import SNAKEMAKE, workdir

CONFIG = yaml.safe_load((Path(__file__).parents[1] / "config" / "tradeoff.yaml").read_text())
BASE = CONFIG["base"]


def ratio(s):
    return s.time_step / s.collision_time()


def test_stiffness_rung_keeps_the_time_step_fraction():
    base = study_from_dict(dict(BASE))
    stiff = study_from_dict(rung_doc(BASE, "youngs_modulus", 1e9))
    assert stiff.material.youngs_modulus == 1e9
    assert ratio(stiff) == pytest.approx(ratio(base), rel=1e-9)
    assert stiff.time_step < base.time_step / 5


def test_size_rung_scales_radius_count_and_height():
    big = study_from_dict(rung_doc(BASE, "size", 16.4))
    base = study_from_dict(dict(BASE))
    scale = 16.4 * base.diameter / base.silo_radius
    assert big.silo_radius / big.diameter == pytest.approx(16.4)
    assert big.count == round(base.count * scale ** 3)
    assert big.silo_height == pytest.approx(base.silo_height * scale)


def test_size_rungs_at_another_stiffness_scale_the_time_step_as_the_stiffness_rung():
    spec = {"kind": "size", "youngs_modulus": 5.46e7, "rungs": [6.0, 16.4], "reference": 16.4}
    stiff = study_from_dict(rung_doc(BASE, "youngs_modulus", 5.46e7))
    big = study_from_dict(rung_doc(BASE, "size_stiff", 16.4, spec))
    assert big.material.youngs_modulus == 5.46e7 and big.time_step == stiff.time_step
    assert big.silo_radius / big.diameter == pytest.approx(16.4)
    # its rung at the base's size is the stiffness rung itself (so the two share their runs)
    levers = {"youngs_modulus": {"rungs": [1e7, 5.46e7], "reference": 1e7}, "size_stiff": spec}
    rung_sim = simulations(BASE, levers)[1]
    assert rung_sim[("size_stiff", 6.0)] == rung_sim[("youngs_modulus", 5.46e7)] != "base"


def test_dt_rungs_set_the_fraction_also_at_a_low_restitution():
    s = study_from_dict(rung_doc(BASE, "dt_fraction", 0.1))
    assert ratio(s) == pytest.approx(0.1)
    low = study_from_dict(rung_doc(BASE, "dt_fraction_e03", 0.2, CONFIG["levers"]["dt_fraction_e03"]))
    assert low.material.restitution == 0.3 and ratio(low) == pytest.approx(0.2)


def test_rungs_with_the_same_physics_share_one_simulation():
    # with the size ladder at the base's stiffness that config/tradeoff.yaml leaves out (its comment)
    levers = {**CONFIG["levers"], "size": {"rungs": [6.0, 9.0, 16.4], "reference": 16.4}}
    sims, rung_sim = simulations(BASE, levers)
    assert rung_sim[("youngs_modulus", 1e7)] == rung_sim[("size", 6.0)] == "base"
    assert rung_sim[("duration", 0.6)] == rung_sim[("cg_width", 2.0)] == "base"
    # the combined profile rung (Y = 1e7, dt / t_c = 0.04) is the dt ladder's 0.04 rung
    assert rung_sim[("combined", 0.0)] == rung_sim[("dt_fraction", 0.04)]
    combined_ref = study_from_dict(sims[rung_sim[("combined", 1.0)]])
    assert combined_ref.material.youngs_modulus == 5.46e9
    assert ratio(combined_ref) == pytest.approx(0.01)


LEVERS = {"dt_fraction": {"rungs": [0.01, 0.1, 0.4], "reference": 0.01}}
CASES = [(0.03, 0.3), (0.03, 1.0)]


def transient_record(q: float, t_steady: float, duration: float = 1.2, dt: float = 1e-3):
    """A discharge record whose rate is q / 2 before t_steady and q after (kg/s), and its CG
    summary: the opening transient that the flow_skip lever measures."""
    t = np.arange(0.0, duration + dt / 2, dt)
    m = np.where(t < t_steady, 0.5 * q * t, 0.5 * q * t_steady + q * (t - t_steady))
    dis = xr.Dataset({"discharged_mass": ("time", m), "clog_start": ("clog", np.zeros(0)),
                      "clog_end": ("clog", np.zeros(0))}, coords={"time": t},
                     attrs={"total_mass": 10.0 * q * duration, "duration": duration})
    frames = np.arange(0.2, duration + 1e-9, 0.05)
    cg = xr.Dataset({"frame_time": ("frame", frames),
                     "kinetic_pressure_frames": ("frame", 1.0 + frames),
                     "kinetic_pressure": 1.0 + frames.mean(),
                     "orifice_volume_fraction_mean": 0.3, "orifice_velocity_z_mean": -0.4})
    return dis, cg


def test_the_window_start_lever_moves_q_by_the_transient_it_keeps_and_gives_no_fields():
    from silostudy.reduce.flowrate import run_flow_rate
    q, t_steady = 0.2, 0.3
    dis, cg = transient_record(q, t_steady)
    rule = FlowingRule(skip=0.2, max_fraction=0.9)
    for skip, expected in ((0.4, q), (0.1, (0.5 * q * 0.2 + q * 0.9) / 1.1)):
        d, r, fields, scale = statistics_rung("flow_skip", skip, dis, cg, rule)
        assert r.skip == skip and r.max_fraction == rule.max_fraction and scale == 1.0
        assert run_flow_rate(d, r)[0].value == pytest.approx(expected, rel=1e-9)
        assert all(np.isnan(v) for v in fields.values())
    # the duration lever: the record and the <p_k> frames cut, the cost scaled
    d, r, fields, scale = statistics_rung("duration", 0.6, dis, cg, rule)
    assert r == rule and scale == pytest.approx(0.5) and float(d.time[-1]) <= 0.6 + 1e-9
    assert fields["kinetic_pressure"] == pytest.approx(1.0 + np.arange(0.2, 0.6 + 1e-9, 0.05).mean())
    assert np.isnan(fields["orifice_velocity_z_mean"])
    # any other lever: the run as it is
    d, r, fields, scale = statistics_rung("youngs_modulus", 1e7, dis, cg, rule)
    assert d is dis and r == rule and fields["orifice_volume_fraction_mean"] == 0.3


def test_statistics_rungs_outside_the_record_are_refused_naming_the_key():
    base = dict(BASE, discharge=dict(BASE["discharge"], duration=1.2),
                flowrate={"skip": 0.2, "max_fraction": 0.6})
    check_statistics_levers(base, {"flow_skip": {"rungs": [0.1, 0.4], "reference": 0.4},
                                   "duration": {"rungs": [0.6, 1.2], "reference": 1.2}})
    with pytest.raises(ConfigError, match=r"levers.flow_skip.rungs': \[1.15\]; allowed: from 0 to 1.1 s"):
        check_statistics_levers(base, {"flow_skip": {"rungs": [0.1, 1.15], "reference": 0.1}})
    with pytest.raises(ConfigError, match=r"levers.short.rungs': \[0.25, 1.5\]; allowed: from 0.3 to 1.2"):
        check_statistics_levers(base, {"short": {"kind": "duration", "rungs": [0.25, 1.5, 1.2],
                                                 "reference": 1.2}})


def values_of(q_ref, shift, sd, n, rng, cost=10.0):
    """Per-run Q: the reference's per fill, each rung `shift` off it with paired scatter `sd`."""
    entries = []
    fill = q_ref * (1 + rng.normal(scale=0.05, size=n))       # a wide fill-to-fill spread
    for value, s in zip(LEVERS["dt_fraction"]["rungs"], shift):
        for j in range(len(CASES)):
            for r in range(n):
                q = fill[r] * (1 + s) * (1 + rng.normal(scale=sd)) * (0.97 if j == 0 else 1.0)
                entries.append({"lever": "dt_fraction", "value": value, "case": j,
                                "replicate": r, "Q": q, "kinetic_pressure": 10 * q,
                                "core_seconds": cost / value, "particle_steps": 1e8 / value})
    return run_values(entries, LEVERS, CASES, list(range(1, n + 1)))


def test_paired_errors_cancel_the_fill_and_the_certified_table_takes_the_cheapest_resolved(rng):
    table = tradeoff_table(values_of(0.3, [0.0, -0.004, -0.08], 0.003, 8, rng), LEVERS)
    e = table.sel(rung="dt_fraction=0.1", case="D30mm_f0.3Hz")
    # the 5% fill spread cancels: the interval is set by the 0.3% paired scatter
    assert abs(float(e.Q_error) + 0.004) < float(e.Q_error_ci95) < 0.006
    assert float(table.sel(rung="dt_fraction=0.01").Q_error.isel(case=0)) == 0.0
    cert = certified_table(table)
    q = cert.sel(quantity="Q D30mm_f0.3Hz", lever="dt_fraction")
    assert str(q.cheapest_rung.sel(within=0.01).values) == "dt_fraction=0.1"
    assert str(q.cheapest_rung.sel(within=0.05).values) == "dt_fraction=0.1"
    assert float(q.cheapest_value.sel(within=0.01)) == 0.1
    big = q.sel(within=0.01)
    assert float(big.core_seconds) == pytest.approx(100.0)
    assert float(q.reference_core_seconds) == pytest.approx(1000.0)
    text = profile_table(cert)
    assert "| Q D30mm_f0.3Hz | dt_fraction | 0.1 (" in text
    # the orifice means were not given: not measured by the lever, so not "uncertified" either
    assert bool(cert.measured.sel(quantity="Q D30mm_f0.3Hz", lever="dt_fraction"))
    assert not cert.measured.sel(quantity="orifice_velocity_z_mean D30mm_f0.3Hz").any()
    assert "orifice_velocity_z_mean" not in text


def test_an_error_larger_than_its_interval_is_not_certified_and_noise_is_not_resolved(rng):
    table = tradeoff_table(values_of(0.3, [0.0, 0.0, -0.08], 0.05, 3, rng), LEVERS)
    cert = certified_table(table)
    assert str(cert.cheapest_rung.sel(quantity="Q D30mm_f0.3Hz", lever="dt_fraction",
                                      within=0.01).values) == "none"


def test_the_profiles_say_which_precision_targets_the_levers_reached(rng):
    target = {"Q D30mm_f0.3Hz": 0.015}
    tight = certified_table(tradeoff_table(values_of(0.3, [0.0, -0.004, -0.08], 0.003, 8, rng),
                                           LEVERS, target))
    assert "Q D30mm_f0.3Hz +-1.5%: reached by dt_fraction; not reached by none" in \
        profile_table(tight)
    # 5% paired scatter and 3 fills: the half-width is far above 1.5%, and the text says so
    loose = tradeoff_table(values_of(0.3, [0.0, 0.0, -0.08], 0.05, 3, rng), LEVERS, target)
    widest = float(loose.Q_error_ci95.sel(case="D30mm_f0.3Hz").max())
    assert widest > 0.015
    assert (f"reached by no lever; not reached by dt_fraction (up to +-{widest:.1%}, 3 pairs)"
            in profile_table(certified_table(loose)))


def test_plan_gives_each_lever_its_stein_total_within_the_budget(rng):
    values = values_of(0.3, [0.0, -0.004, -0.08], 0.01, 3, rng)
    rung_sim = {("dt_fraction", v): f"dt-{v:g}" for v in LEVERS["dt_fraction"]["rungs"]}
    targets = {"Q": {"D30mm_f0.3Hz": 0.01}}
    plan, need, cost = plan_replicates(values, LEVERS, targets, 3, 20, 100.0, rung_sim)
    assert need["dt_fraction"] > 3 and set(plan.values()) == {need["dt_fraction"]}
    spent = float(np.nansum(values.core_seconds.values))
    # a budget for one more replicate only: every simulation of the lever gets it
    per_replicate = spent / 3
    plan, _, cost = plan_replicates(values, LEVERS, targets, 3, 20,
                                    (spent + 1.5 * per_replicate) / 3600, rung_sim)
    assert set(plan.values()) == {4} and cost <= spent + 1.5 * per_replicate
    # run afresh, the plan costs its fills at the recorded mean per fill: 4 of 3 pilot fills
    assert fresh_core_seconds(values, rung_sim, plan) == pytest.approx(spent * 4 / 3)


def test_the_budget_counts_a_simulation_that_several_rungs_share_once(rng):
    """Rungs that run one simulation (a lever's reference that is another's rung, the statistical
    levers' rungs on the base runs) carry the same runs: what the plan counts as spent takes
    each simulation once, at its full cost, so a budget the runs fit is not read as spent."""
    values = values_of(0.3, [0.0, -0.004, -0.08], 0.01, 3, rng)
    shared = {("dt_fraction", 0.01): "ref", ("dt_fraction", 0.1): "fast",
              ("dt_fraction", 0.4): "fast"}
    per_rung = values.core_seconds.sum(["case", "replicate"])
    ref, fast = (float(per_rung.sel(rung=f"dt_fraction={v:g}")) for v in (0.01, 0.1))
    assert recorded_core_seconds(values, shared) == pytest.approx(ref + fast)
    assert recorded_core_seconds(values, shared) < float(per_rung.sum())
    # a budget for the pilot and one more replicate of both simulations, counted once
    budget = ((ref + fast) * 4 / 3 + 1.0) / 3600
    plan, need, cost = plan_replicates(values, LEVERS, {"Q": {"D30mm_f0.3Hz": 0.01}}, 3, 20,
                                       budget, shared)
    assert need["dt_fraction"] > 4 and plan == {"ref": 4, "fast": 4}
    assert cost == pytest.approx((ref + fast) * 4 / 3)


def test_plan_keeps_the_replicates_already_run_when_the_budget_is_smaller(rng):
    """A study resumed with a smaller budget (or with a lever added that takes its share) uses
    every fill already run, and runs no more."""
    values = values_of(0.3, [0.0, -0.004, -0.08], 0.01, 3, rng)     # the pilot
    rung_sim = {("dt_fraction", v): f"dt-{v:g}" for v in LEVERS["dt_fraction"]["rungs"]}
    targets = {"Q": {"D30mm_f0.3Hz": 0.05}}
    plan, _, _ = plan_replicates(values, LEVERS, targets, 3, 20, 1e-6, rung_sim)
    assert set(plan.values()) == {3}
    already = {"dt-0.01": 6, "dt-0.1": 5, "dt-0.4": 6}
    plan, _, _ = plan_replicates(values, LEVERS, targets, 3, 20, 1e-6, rung_sim, already)
    assert plan == already


def test_fills_on_disk_counts_the_leading_complete_fills(tmp_path):
    from silostudy.tradeoff import fills_on_disk
    seeds = [11, 12, 13, 14]
    runs = [("sim", case, r, 1.0) for case in ("A", "B") for r in range(4)]
    for case, r in [("A", 0), ("B", 0), ("A", 1), ("B", 1), ("A", 2), ("A", 3), ("B", 3)]:
        for sub in (f"sims/sim/{case}/seed{seeds[r]}", f"cg/sim/w1/{case}/seed{seeds[r]}"):
            (tmp_path / sub).mkdir(parents=True)
        (tmp_path / f"sims/sim/{case}/seed{seeds[r]}/discharge.nc").touch()
        (tmp_path / f"cg/sim/w1/{case}/seed{seeds[r]}/kinetic_pressure.nc").touch()
    # fill 3 (index 2) lacks case B: fills 1 and 2 count, fill 4 after the gap does not
    assert fills_on_disk(str(tmp_path), runs, seeds) == {"sim": 2}


def test_a_rung_that_went_bad_is_recorded_never_certified_and_gets_no_more_fills(rng):
    """dt / t_c = 0.4 blew up in every fill: its runs are recorded as unstable (no values), the
    table counts them with the cause, the certified table and the plan pass it over."""
    good = values_of(0.3, [0.0, -0.004, -0.08], 0.01, 3, rng)
    entries = []
    for i, value in enumerate(LEVERS["dt_fraction"]["rungs"]):
        for j in range(len(CASES)):
            for r in range(3):
                if value == 0.4:
                    entries.append({"lever": "dt_fraction", "value": value, "case": j,
                                    "replicate": r, "unstable": 1.0, "core_seconds": 1.0,
                                    "problem": "fill: overlap of 86% of a grain diameter"})
                else:
                    entries.append({"lever": "dt_fraction", "value": value, "case": j,
                                    "replicate": r, "unstable": 0.0,
                                    **{k: float(good[k].values[i, j, r]) for k in
                                       ("Q", "kinetic_pressure", "core_seconds",
                                        "particle_steps")}})
    values = run_values(entries, LEVERS, CASES, [1, 2, 3])
    table = tradeoff_table(values, LEVERS)
    bad = table.sel(rung="dt_fraction=0.4")
    assert bad.unstable_runs.values.tolist() == [3.0, 3.0]
    assert np.isnan(bad.Q_error.values).all() and int(bad.replicates.sum()) == 0
    assert int(table.unstable_runs.sel(rung="dt_fraction=0.1").sum()) == 0
    cert = certified_table(table)
    assert "dt_fraction=0.4 (6 of 6 runs: fill: overlap of 86%" in cert.attrs["unstable"]
    assert "dt_fraction=0.4" not in set(cert.cheapest_rung.values.ravel())
    assert "dt_fraction=0.4 (6 of 6 runs" in profile_table(cert).splitlines()[-1]
    # even a rung with some fills that went bad is not certified from the others
    values["Q"].values[2, :, 0] = values["Q"].values[0, :, 0]
    values["unstable"].values[2, :, 1:] = 0.0
    values["Q"].values[2, :, 1:] = values["Q"].values[0, :, 1:]
    table = tradeoff_table(values, LEVERS)
    assert np.isfinite(table.Q_error.sel(rung="dt_fraction=0.4")).all()
    assert "dt_fraction=0.4" not in set(certified_table(table).cheapest_rung.values.ravel())
    # the plan: an unreachable target asks for the maximum, but not for the rung that went bad
    values = run_values(entries, LEVERS, CASES, [1, 2, 3])
    rung_sim = {("dt_fraction", v): f"dt-{v:g}" for v in LEVERS["dt_fraction"]["rungs"]}
    plan, need, _ = plan_replicates(values, LEVERS, {"Q": {"D30mm_f0.3Hz": 0.001}}, 3, 8, 100.0,
                                    rung_sim)
    assert need["dt_fraction"] == 8
    assert plan["dt-0.01"] == plan["dt-0.1"] == 8 and plan["dt-0.4"] == 3
    # a reference that went bad in one fill at one case (the paper's size at 1 Hz): nothing of
    # its lever is certified at that case and in the contrast, and the lever gets no more fills
    values = values_of(0.3, [0.0, -0.004, -0.001], 0.003, 8, rng)
    values["unstable"] = xr.zeros_like(values["Q"])
    values["unstable_cause"] = ("rung", np.array(["", "", ""]))
    table = tradeoff_table(values, LEVERS)
    assert "dt_fraction=0.4" in set(certified_table(table).cheapest_rung.values.ravel())
    values["unstable"].values[0, 1, 3] = 1.0
    values["Q"].values[0, 1, 3] = np.nan
    table = tradeoff_table(values, LEVERS)
    cert = certified_table(table).cheapest_rung
    assert set(cert.sel(quantity=["Q D30mm_f1Hz", "kinetic_pressure D30mm_f1Hz",
                                  "Q contrast D30mm_f0.3Hz / D30mm_f1Hz"]).values.ravel()) == {"none"}
    assert str(cert.sel(quantity="Q D30mm_f0.3Hz", within=0.05).item()) == "dt_fraction=0.4"
    plan, need, _ = plan_replicates(values, LEVERS, {"Q": {"D30mm_f0.3Hz": 0.0001}}, 8, 10,
                                    100.0, rung_sim)
    assert need["dt_fraction"] == 8 and set(plan.values()) == {8}


def test_fill_and_discharge_record_a_run_that_went_bad_when_asked(tmp_path):
    """Y = 2e5 Pa trips the 5% overlap guard in the smoke fill within 0.02 s: exit 3 without
    --record-unstable; with it, exit 0 and stand-ins carrying the cause, passed on to the
    discharge."""
    from silostudy.cli import main
    from silostudy.silo.unstable import problem_of
    config = tmp_path / "soft.yaml"
    config.write_text(yaml.safe_dump(rung_doc(SMOKE["base"], "youngs_modulus", 2e5)))
    fill = tmp_path / "fill.nc"
    assert main(["fill", str(config), "--seed", "1", "--out", str(fill)]) == 3
    assert not fill.exists()
    assert main(["fill", str(config), "--seed", "1", "--out", str(fill), "--record-unstable"]) == 0
    assert "overlap of" in problem_of(fill) and "limit 5%" in problem_of(fill)
    out = tmp_path / "run"
    assert main(["discharge", str(config), "--fill", str(fill), "--diameter", "0.022",
                 "--frequency", "0.5", "--out", str(out), "--record-unstable"]) == 0
    for name in ("discharge.nc", "snapshots.nc"):
        assert problem_of(out / name).startswith("from its fill: fill: overlap of")
    # an output with data and no mark is no stand-in
    xr.Dataset({"x": ("i", [1.0])}, attrs={"seed": 1}).to_netcdf(tmp_path / "real.nc")
    assert problem_of(tmp_path / "real.nc") is None


SMOKE = {
    "study": "tradeoff_smoke",
    "base": {"study": "tradeoff_smoke",
             "material": {"youngs_modulus": 5e6, "poisson_ratio": 0.3, "restitution": 0.9,
                          "friction": 0.5, "density": 2655.0},
             "grains": {"diameter": 5.8e-3, "count": 150}, "silo": {"radius": 0.017, "height": 0.1},
             "time_step": 3e-5, "fill": {"seeds": [1, 2, 3], "min_time": 0.05, "max_time": 2.0},
             "discharge": {"duration": 0.4, "clog_time": 0.2,
                           "snapshots": {"interval": 0.05, "start": 0.1}},
             "flowrate": {"skip": 0.05, "max_fraction": 0.8},
             "coarse_graining": {"nr": 10, "nz": 15}},
    "cases": [[0.022, 0.5], [0.022, 1.0]],
    "replicates": {"pilot": 2, "max": 3, "budget_core_hours": 1.0},
    "targets": {"Q": {"D22mm_f0.5Hz": 0.001}},
    "levers": {"dt_fraction": {"rungs": [0.02, 0.2], "reference": 0.02},
               "duration": {"rungs": [0.2, 0.4], "reference": 0.4},
               "flow_skip": {"rungs": [0.05, 0.15], "reference": 0.15},
               "cg_width": {"rungs": [0.5, 1.0], "reference": 1.0},
               # trips the overlap guard in the fill (recorded as unstable, not a failed job)
               "youngs_modulus": {"rungs": [5e6, 2e5], "reference": 5e6}},
}


@pytest.mark.slow
def test_smoke_trade_study_through_snakemake(tmp_path):
    wd = workdir(tmp_path)
    (wd / "config/tradeoff_smoke.yaml").write_text(yaml.safe_dump(SMOKE))
    res = subprocess.run(SNAKEMAKE + ["-j2", "tradeoff", "--configfile",
                                      "config/tradeoff_smoke.yaml"], cwd=wd, capture_output=True,
                         text=True, timeout=1200)
    assert res.returncode == 0, res.stderr[-3000:]
    out = wd / "results/tradeoff_smoke"
    table = xr.load_dataset(out / "tradeoff.nc")
    # the unreachable 0.1% target: the plan went to max (3 fills) for the dt lever
    assert int(table.replicates.sel(rung="dt_fraction=0.2").max()) == 3
    e = table.sel(rung="dt_fraction=0.2")
    assert np.all(np.isfinite(e.Q_error.values)) and np.all(np.isfinite(e.Q_error_ci95.values))
    assert np.isfinite(table.contrast_error.sel(rung="dt_fraction=0.2")).all()
    # the window's start: Q of the base runs, no fields
    skip = table.sel(rung="flow_skip=0.05")
    assert np.isfinite(skip.Q_error.values).all() and np.isnan(skip.kinetic_pressure_error).all()
    cert = xr.load_dataset(out / "certified.nc")
    assert cert.cheapest_rung.dims == ("quantity", "lever", "within")
    assert (out / "profiles.md").read_text().startswith("| quantity |")
    soft = table.sel(rung="youngs_modulus=200000")
    assert soft.unstable_runs.values.tolist() == [2.0, 2.0]        # the pilot, no more
    assert "overlap of" in str(soft.unstable_cause.values)
    assert "youngs_modulus=200000 (4 of 4 runs" in (out / "profiles.md").read_text()
    assert (out / "tradeoff.png").stat().st_size > 10000
    assert "<table>" in (out / "certified.html").read_text()
    # resumed with a budget that would stop at the pilot: the plan keeps the third fill the
    # dt lever has run, the table still uses it, and nothing new runs; once more: nothing to do
    resumed = dict(SMOKE, replicates={"pilot": 2, "max": 3, "budget_core_hours": 1e-6})
    (wd / "config/tradeoff_smoke.yaml").write_text(yaml.safe_dump(resumed))
    res = subprocess.run(SNAKEMAKE + ["-j2", "tradeoff", "--configfile",
                                      "config/tradeoff_smoke.yaml", "--forcerun", "tradeoff_plan"],
                         cwd=wd, capture_output=True, text=True, timeout=600)
    assert res.returncode == 0, res.stderr[-3000:]
    assert "rule tradeoff_discharge" not in res.stdout + res.stderr
    plan = yaml.safe_load((out / "plan.yaml").read_text())
    assert max(plan.values()) == 3
    table = xr.load_dataset(out / "tradeoff.nc")
    assert int(table.replicates.sel(rung="dt_fraction=0.2").max()) == 3
    res = subprocess.run(SNAKEMAKE + ["-j2", "tradeoff", "--configfile",
                                      "config/tradeoff_smoke.yaml", "-n"],
                         cwd=wd, capture_output=True, text=True, timeout=600)
    assert res.returncode == 0 and "Nothing to be done" in res.stdout + res.stderr
