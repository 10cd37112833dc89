"""Reducers on synthetic inputs with known answers: flow rate with clogs, Eq. (1) fits, Dmin(0)."""
import numpy as np
import pytest
import xarray as xr

from silostudy.reduce.fits import eq1, fit_eq1, fits_table, linear_extrapolation
from silostudy.reduce.flowrate import clogged_for_good, flowrate_table, run_flow_rate
from silostudy.reduce.intervals import FlowingRule


def synthetic_run(q, duration=10.0, dt=1e-3, noise=0.0, clogs=(), D=0.02, f=0.0, seed=0,
                  status="finished"):
    """M(t) rising at q kg/s, flat during each clog (start, end), with random jitter."""
    rng = np.random.default_rng(seed)
    t = np.arange(0.0, duration + dt / 2, dt)
    rate = np.full_like(t, q)
    for a, b in clogs:
        rate[(t > a) & (t < (duration if np.isnan(b) else b))] = 0.0
    m = np.concatenate([[0.0], np.cumsum(rate[1:] * dt)])
    # jitter that keeps M non-decreasing (grains leave one at a time)
    m = np.maximum.accumulate(m + rng.normal(scale=noise, size=m.shape))
    total = 10 * m[-1] + 1.0
    return xr.Dataset(
        {"discharged_mass": ("time", m), "grains_in_silo": ("time", np.zeros_like(t)),
         "clog_start": ("clog", np.array([c[0] for c in clogs], dtype=float)),
         "clog_end": ("clog", np.array([c[1] for c in clogs], dtype=float))},
        coords={"time": t},
        attrs={"total_mass": total, "n_grains": 1000, "orifice_diameter": D,
               "rotation_frequency": f, "grain_diameter": 5.8e-3, "status": status, "seed": 0})


def test_flow_rate_recovers_the_slope_within_its_ci_and_skips_clogs():
    q = 0.05
    runs = [synthetic_run(q, noise=2e-4, clogs=[(3.0, 4.5), (7.0, 7.8)], seed=s) for s in range(3)]
    for k, r in enumerate(runs):
        r.attrs["seed"] = k
    table = flowrate_table(runs, FlowingRule(skip=0.2, max_fraction=1.0))
    cell = table.isel(D=0, f=0)
    assert str(cell.Q_method.values) == "replicates" and int(cell.n_replicates) == 3
    # the jitter's running maximum biases M(t) by ~0.2%: no coverage claim here (test_intervals)
    assert float(cell.Q) == pytest.approx(q, rel=0.005) and float(cell.Q_ci95) < 0.05 * q
    # with the clogs counted as flowing the rate would be 23% low: they were excluded
    est, flowing = run_flow_rate(runs[0], FlowingRule(skip=0.2, max_fraction=1.0))
    assert flowing == pytest.approx(10.0 - 0.2 - 1.5 - 0.8, abs=0.01)
    assert est.value == pytest.approx(q, rel=0.01)


def test_clog_that_never_breaks_is_excluded_to_the_end():
    run = synthetic_run(0.02, clogs=[(2.0, np.nan)], status="clogged")
    est, flowing = run_flow_rate(run, FlowingRule(skip=0.0, max_fraction=1.0))
    assert flowing == pytest.approx(2.0, abs=2e-3)
    assert est.value == pytest.approx(0.02, rel=1e-6)
    assert clogged_for_good(run)


def test_a_run_that_hardly_flowed_has_no_rate_and_one_fill_uses_its_within_run_interval():
    short = synthetic_run(0.02, duration=0.08)
    est, _ = run_flow_rate(short, FlowingRule(skip=0.0, max_fraction=1.0, min_flowing_time=0.1))
    assert np.isnan(est.value)
    table = flowrate_table([synthetic_run(0.02, duration=2.0, noise=1e-5)],
                           FlowingRule(skip=0.0, max_fraction=1.0))
    assert str(table.Q_method.values[0, 0]) == "within-run blocking"
    assert np.isfinite(float(table.Q_ci95[0, 0]))


def test_flowrate_table_has_dims_units_and_grains_per_second():
    runs = [synthetic_run(0.01 * (i + 1), D=d, f=f, seed=i)
            for i, (d, f) in enumerate([(0.02, 0.0), (0.02, 1.0), (0.03, 0.0), (0.03, 1.0)])]
    table = flowrate_table(runs, FlowingRule(skip=0.0, max_fraction=1.0))
    assert table.Q.dims == ("D", "f") and table.Q.attrs["units"] == "kg s-1"
    assert table.Q_run.dims == ("D", "f", "replicate")
    assert table.Q.sel(D=0.03, f=1.0) == pytest.approx(0.04, rel=1e-6)
    grain_mass = runs[0].attrs["total_mass"] / 1000
    assert float(table.Q_grains.sel(D=0.02, f=0.0)) == pytest.approx(0.01 / grain_mass, rel=1e-6)


TRUE = (3.0, 2.5, 4.0e-3)


def test_eq1_fit_recovers_known_parameters_within_errors():
    rng = np.random.default_rng(7)
    D = np.array([0.012, 0.015, 0.02, 0.025, 0.03, 0.036, 0.048])
    q = eq1(D, *TRUE)
    sigma = 0.01 * q
    res = fit_eq1(D, q + rng.normal(scale=sigma), sigma)
    assert res["status"] == "ok"
    for p, true, err in zip(res["params"], TRUE, res["stderr"]):
        assert abs(p - true) < 3 * err
    dmin_true = TRUE[2] * np.log(TRUE[1])
    assert abs(res["Dmin"] - dmin_true) < 3 * res["Dmin_stderr"]


def test_fit_with_fewer_than_four_sizes_is_reported_not_faked():
    res = fit_eq1([0.02, 0.03, 0.04], eq1(np.array([0.02, 0.03, 0.04]), *TRUE))
    assert res["status"] == "underdetermined" and np.all(np.isnan(res["params"]))


def test_dmin_extrapolation_of_exact_linear_data_is_exact():
    f = np.array([0.1, 0.3, 0.5, 1.0])
    line = linear_extrapolation(f, 9e-3 - 2e-3 * f)
    assert line["intercept"] == pytest.approx(9e-3, rel=1e-12)
    assert line["slope"] == pytest.approx(-2e-3, rel=1e-10)


def test_fits_table_from_a_flowrate_table():
    D = np.array([0.012, 0.015, 0.02, 0.025, 0.03])
    freqs = np.array([0.0, 0.5, 1.0])
    a2 = 4e-3
    a1 = np.array([4.0, 3.0, 2.0])
    Q = np.stack([eq1(D, 3.0, a, a2) for a in a1], axis=1)
    flow = xr.Dataset({"Q": (("D", "f"), Q), "Q_ci95": (("D", "f"), 0.01 * Q)},
                      coords={"D": D, "f": freqs}, attrs={"grain_diameter": 5.8e-3})
    fits = fits_table(flow)
    assert list(fits.fit_status.values) == ["ok"] * 3
    assert np.allclose(fits.Dmin.values, a2 * np.log(a1), rtol=1e-4)
    assert fits.Dmin.attrs["units"] == "m"
    assert fits.covariance.dims == ("f", "param", "param2")


def test_summary_fits_table_reads_each_interval_as_given_and_its_slope_verdict_by_its_bounds():
    """summary.md's fit lines: the bootstrap's bounds as they are (not made symmetric), and the
    Dmin(f) slope resolved when its interval excludes 0, however unevenly it lies about the
    value (slope 0.1 mm/Hz in [0.05, 0.5]: resolved; a symmetric reading, 0.1 +- 0.225, is not)."""
    from silostudy.reduce.summary import fits_markdown
    d, f = 5.8e-3, np.array([0.3, 1.0])
    bound = ("f", "bound")
    fits = xr.Dataset(
        {"C": ("f", [1800.0, 1900.0]), "C_interval": (bound, [[1600.0, 2400.0], [1500.0, 2000.0]]),
         "alpha1": ("f", [1.5, 1.2]), "alpha1_interval": (bound, [[1.1, 2.2], [1.0, 1.7]]),
         "alpha2": ("f", [0.02, 0.03]), "alpha2_interval": (bound, [[0.015, 0.04], [0.02, 0.07]]),
         "Dmin": ("f", [0.01, 0.006]), "Dmin_interval": (bound, [[0.006, 0.012], [-0.001, 0.009]]),
         "fit_status": ("f", ["ok", "ok"]), "Dmin_slope": 1e-4,
         "Dmin_slope_interval": ("bound", [5e-5, 5e-4]), "Dmin_at_f0": 0.012,
         "Dmin_at_f0_interval": ("bound", [0.0066, 0.0169])},
        coords={"f": f, "bound": ["low", "high"]})
    text = "\n".join(fits_markdown(fits, d))
    assert "| 0.3 | 1.8e+03 [1.6e+03, 2.4e+03] | 1.5 [1.1, 2.2] | 20 [15, 40] |" in text
    assert f"slope {1e-4 / d:.3g} [{5e-5 / d:.3g}, {5e-4 / d:.3g}] d/Hz (resolved)" in text
    fits["Dmin_slope_interval"] = ("bound", [-5e-5, 5e-4])
    assert "d/Hz (not resolved)" in "\n".join(fits_markdown(fits, d))
