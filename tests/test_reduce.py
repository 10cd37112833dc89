"""Reducers on synthetic inputs with known answers: flow rate with clogs, Eq. (1) fits, Dmin(0)."""
import numpy as np
import pytest
import xarray as xr

from silostudy.reduce.fits import eq1, fit_eq1, fits_table, linear_extrapolation
from silostudy.reduce.flowrate import FlowRateSettings, flow_rate, flowing_windows, flowrate_table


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
               "rotation_frequency": f, "grain_diameter": 5.8e-3, "status": status})


def test_flow_rate_recovers_the_slope_within_its_ci_and_skips_clogs():
    q = 0.05
    runs = [synthetic_run(q, noise=2e-4, clogs=[(3.0, 4.5), (7.0, 7.8)], seed=s) for s in range(3)]
    res = flow_rate(runs, FlowRateSettings(window=0.2, skip=0.2, max_fraction=1.0))
    assert abs(res["Q"] - q) < res["Q_ci95"]
    assert res["Q_ci95"] < 0.05 * q
    # with the clogs counted as flowing, the mean would be 23% low: they were excluded
    flat = flowing_windows(runs[0], FlowRateSettings(window=0.2, skip=0.2, max_fraction=1.0))
    assert flat.min() > 0.5 * q


def test_clog_that_never_breaks_is_excluded_to_the_end():
    run = synthetic_run(0.02, clogs=[(2.0, np.nan)], status="clogged")
    windows = flowing_windows(run, FlowRateSettings(window=0.1, skip=0.0, max_fraction=1.0))
    assert len(windows) == 20  # 0..2 s only (the clog starts at 2 s): 20 whole windows of 0.1 s
    assert np.allclose(windows, 0.02)


def test_too_few_windows_give_nan_ci_not_a_number():
    run = synthetic_run(0.02, duration=0.25)
    res = flow_rate([run], FlowRateSettings(window=0.1, skip=0.0, max_fraction=1.0))
    assert res["n_windows"] == 2 and np.isnan(res["Q_ci95"]) and np.isfinite(res["Q"])


def test_flowrate_table_has_dims_units_and_grains_per_second():
    runs = [synthetic_run(0.01 * (i + 1), D=d, f=f, seed=i)
            for i, (d, f) in enumerate([(0.02, 0.0), (0.02, 1.0), (0.03, 0.0), (0.03, 1.0)])]
    table = flowrate_table(runs, FlowRateSettings(window=0.5, skip=0.0, max_fraction=1.0))
    assert table.Q.dims == ("D", "f") and table.Q.attrs["units"] == "kg s-1"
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
