"""Coverage of the Eq. (1) fit intervals (silostudy.reduce.fits) on synthetic studies with a known
answer: C, alpha1, alpha2 and Dmin at each f > 0, the slope of Dmin(f) and Dmin(0), and claim 4's
C ratio and alpha slopes.

The synthetic studies are benchmarks/fit_coverage.py's (Eq. (1) with C = 1900, alpha2 = 4 mm,
Dmin(f) = (1.52 - 0.62 f) d; the between-fill scatter the real runs show, 1.2% at 6.2 and 7.9 d
and 8-40% at 2.07-3.45 d, skewed (gamma) as intermittent flow is; a fill offset shared by its
cells; small orifices losing a fill's rate with probability 0.15; no rate below 4.8 d at f = 0),
on the 7-size, 4-frequency grid. The 3000-ensemble sweep over 3, 4, 6, 8 and 10 fills, two
more grids and the methods tried is that script's, its result committed as
benchmarks/fit_coverage.json (and read here for what it shows and what the docs' table
says). This test reruns a smaller sweep through the code's own functions (400 ensembles, the
workflow's 400 draws: fewer draws lower the coverage by 0.5-2 points, so they are kept), which
still fails for the earlier method (percentiles, each cell weighted by its own fills' spread:
55-90%). Its band, 90-98.5%, is the sweep's target, 92-98%, widened by the 400-ensemble
estimate's own scatter (1.1-1.4 points).
"""
import importlib.util
import json
import warnings
from pathlib import Path

import numpy as np
import pytest
import xarray as xr

from silostudy.reduce.fits import (BOOTSTRAP, PER_F, SCALARS, bootstrap_over_fills, fits_table,
                                   lines, noise_model_sigma)
from silostudy.reduce.intervals import (MIN_BOOTSTRAP_FILLS, MIN_PER_F_FILLS,
                                        bootstrap_indices, t95,
                                        t_scaled_percentile_interval)
from silostudy.reduce.summary import fits_markdown

ROOT = Path(__file__).resolve().parents[1]
_spec = importlib.util.spec_from_file_location("fit_coverage", ROOT / "benchmarks/fit_coverage.py")
fit_coverage = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(fit_coverage)

ENSEMBLES = 400
DRAWS = 400
BAND = (0.90, 0.985)


def coverage(design, fills, ensembles, draws, weights="noise model", seed=42):
    """Per quantity (per f for PER_F), the fraction of `ensembles` synthetic studies whose
    interval holds the truth: the code's procedure (noise-model weights, t-scaled
    percentiles), or with weights="cells" the earlier one (each cell's own sigma,
    bare percentiles)."""
    rng = np.random.default_rng([seed, fills])
    t = fit_coverage.truth(design)
    freqs = t["f"]
    q_run, cell_sigma = fit_coverage.synthetic_studies(design, fills, ensembles, rng)
    sigma = noise_model_sigma(q_run) if weights == "noise model" else cell_sigma
    point, boot, _jack, status = bootstrap_over_fills(t["D"], freqs, q_run, sigma, draws, rng)
    fitted = (freqs > 0) & (status == 0)
    truths = {**t, "alpha1_slope": lines(freqs, np.where(fitted, t["alpha1"], np.nan))[1]}
    out = {}
    for name in PER_F + SCALARS:
        for jf in (np.nonzero(freqs > 0)[0] if name in PER_F else [None]):
            v = point[name] if jf is None else point[name][:, jf]
            b = boot[name] if jf is None else boot[name][:, :, jf]
            truth = np.broadcast_to(truths[name] if jf is None else truths[name][jf], v.shape)
            hit = []
            for value, samples, true in zip(v, b, truth):
                if weights == "noise model":
                    lo, hi = t_scaled_percentile_interval(samples, value, fills)
                else:
                    s = samples[np.isfinite(samples)]
                    lo, hi = np.percentile(s, [2.5, 97.5]) if len(s) >= 10 else (np.nan, np.nan)
                hit.append(lo <= true <= hi)
            out[name if jf is None else f"{name}@{freqs[jf]:g}Hz"] = float(np.mean(hit))
    return out


#: over-covers (up to 99.2% with 6-10 fills, above 98% on the 7-size grid of the measured
#: scatter): alpha1 = exp(Dmin / alpha2) has a heavy upper tail, which the percentiles
#: stretch; conservative, so only its lower bound holds
CONSERVATIVE = set(fit_coverage.CONSERVATIVE)


def given(key: str, fills: int) -> bool:
    """Whether fits_table gives quantity `key` an interval with `fills` fills."""
    return fills >= (MIN_PER_F_FILLS if key.split("@")[0] in PER_F else MIN_BOOTSTRAP_FILLS)


@pytest.mark.parametrize("fills", [6, 8, 10])
def test_fit_intervals_cover_the_known_parameters(fills):
    """Every interval the code gives (the line and trends from 6 fills, the per-f parameters
    from 8) covers its truth in 90-98.5% of 400 synthetic studies (the target 92-98% of the
    committed 3000-study sweep, widened by the 400-study estimate's own scatter, 1.1-1.4
    points), claim 4's alpha1 slope at least 90% (CONSERVATIVE)."""
    cov = coverage("dense", fills, ENSEMBLES, DRAWS)
    assert len(cov) == 4 * 3 + 5
    bad = {k: v for k, v in cov.items() if given(k, fills)
           and not BAND[0] <= v <= (1.0 if k in CONSERVATIVE else BAND[1])}
    assert not bad, bad
    assert sum(given(k, fills) for k in cov) == (17 if fills >= MIN_PER_F_FILLS else 5)


def test_the_earlier_method_fails_this_check():
    """200 such studies of 6 fills with the old procedure: every interval but claim 4's alpha1
    slope covers below 90% (~80%): the check above fails it."""
    cov = coverage("dense", 6, 200, DRAWS, weights="cells")
    low = {k for k, v in cov.items() if v < BAND[0]}
    assert low >= set(cov) - CONSERVATIVE, cov


def test_fewer_than_six_fills_give_no_fit_interval():
    """Below MIN_BOOTSTRAP_FILLS (6) the t-scaled interval is NaN: with 3 and 4 fills the worst
    coverage was 82-88% (the per-f Dmin on config/reproduce.yaml's 4-size grid) and 85-91% (the
    line and trends; benchmarks/fit_coverage.json)."""
    assert MIN_BOOTSTRAP_FILLS == 6
    samples = np.random.default_rng(0).normal(size=400)
    assert np.isnan(t_scaled_percentile_interval(samples, 0.0, 5)).all()
    lo, hi = t_scaled_percentile_interval(samples, 0.0, 6)
    # 6 fills: the percentile distances times sqrt(6/5) t(0.975, 5) / 1.96
    k = np.sqrt(6 / 5) * t95(6) / 1.959963984540054
    p = np.percentile(samples, [2.5, 97.5])
    assert (lo, hi) == pytest.approx((k * p[0], k * p[1]), rel=1e-12)
    # a centre outside the percentile range stays inside its own interval
    lo, hi = t_scaled_percentile_interval(samples + 5.0, 0.0, 6)
    assert lo == 0.0 and hi > 5.0


def mc_band(coverage: float, ensembles: int, low: float, high: float) -> bool:
    """Whether a coverage estimated from `ensembles` studies is consistent with a true coverage
    in [low, high]: its 95% Monte Carlo interval, +-1.96 sqrt(p (1 - p) / ensembles) (+-1.0
    point at 92% and 3000 studies), reaches into the band."""
    half = 1.96 * np.sqrt(coverage * (1.0 - coverage) / ensembles)
    return coverage + half >= low and coverage - half <= high


def test_the_committed_sweep_shows_the_method_and_what_it_reaches():
    """benchmarks/fit_coverage.json: >= 3000 ensembles of 3, 4, 6, 8 and 10 fills on three
    grids. Every interval the code gives (given()) covers its truth in 92-98% (alpha1's slope
    92-99.5%: CONSERVATIVE), up to the estimate's Monte Carlo error (mc_band); the earlier
    procedure ("before") covered below 95%, and below "after" everywhere."""
    result = json.loads((ROOT / "benchmarks/fit_coverage.json").read_text())
    seen = set()
    for r in result["results"]:
        E = r["ensembles"]
        assert E >= 3000 and r["draws"] == DRAWS
        seen.add((r["design"], r["fills"]))
        after, before = r["coverage"]["after"], r["coverage"]["before"]
        assert max(before.values()) < 0.95
        assert all(before[k] < after[k] for k in after), (r["design"], r["fills"])
        bad = {k: v for k, v in after.items() if given(k, r["fills"]) and not mc_band(
            v, E, 0.92, 0.995 if k.split("@")[0] in CONSERVATIVE else 0.98)}
        assert not bad, (r["design"], r["fills"], bad)
    assert {(g, n) for g in ("reproduce", "dense", "dense-cv3") for n in (3, 4, 6, 8, 10)} <= seen


def test_the_cases_nearest_92_percent_were_pinned_down():
    """The independent studies of the result file ("precise": 10000 studies, another seed, of
    the cases whose coverage came nearest 92% in the sweep, and of 8 fills on the grids where
    6 fell short): on their own (the sweep's figures were picked for being low), every
    interval the code gives covers 92-98% as a point estimate (claim 4's alpha1 slope
    92-99.5%), and the per-f Dmin with 6 fills covers below 92% on the 7-size grid: why
    MIN_PER_F_FILLS is 8."""
    result = json.loads((ROOT / "benchmarks/fit_coverage.json").read_text())
    checks = result["precise"]["results"]
    assert {(r["design"], r["fills"]) for r in checks} == {
        ("dense", 6), ("dense", 8), ("reproduce", 6), ("reproduce", 8), ("dense-cv3", 10)}
    assert not result["precise"]["dirty"]
    for r in checks:
        assert r["ensembles"] >= 10000 and r["seed"] != 0 and r["draws"] == DRAWS
        for k, c in r["coverage"]["after"].items():
            if given(k, r["fills"]):
                assert 0.92 <= c <= (0.995 if k.split("@")[0] in CONSERVATIVE else 0.98), (
                    r["design"], r["fills"], k, c)
    (dense6,) = [r for r in checks if (r["design"], r["fills"]) == ("dense", 6)]
    assert min(v for k, v in dense6["coverage"]["after"].items() if k.startswith("Dmin@")) < 0.92


def test_the_monte_carlo_band():
    """mc_band on cases worked by hand: 91.8% of 3000 studies is +-0.98 points, so it reaches
    92%; 90.5% of 3000 (+-1.05) does not, nor 91.8% of 100000 (+-0.17); at the top 98.3% of
    3000 (+-0.46) reaches 98%, 99.0% (+-0.36) does not."""
    assert mc_band(0.918, 3000, 0.92, 0.98)
    assert not mc_band(0.905, 3000, 0.92, 0.98)
    assert not mc_band(0.918, 100000, 0.92, 0.98)
    assert mc_band(0.983, 3000, 0.92, 0.98)
    assert not mc_band(0.99, 3000, 0.92, 0.98)


def test_the_docs_table_is_the_committed_sweeps():
    """docs/statistics.md's coverage table is fit_coverage.summary_markdown of the result file."""
    result = json.loads((ROOT / "benchmarks/fit_coverage.json").read_text())
    page = (ROOT / "docs/statistics.md").read_text()
    block = page.split("<!-- fit_coverage:begin -->\n")[1].split("<!-- fit_coverage:end -->")[0]
    assert block.strip() == fit_coverage.summary_markdown(result).strip()


@pytest.mark.parametrize("fills", [6, 8])
def test_fits_table_gives_the_procedures_intervals(fills):
    """fits.nc of one synthetic study: the point fits use the noise model's weights and each
    interval is t_scaled_percentile_interval of the same draws (bootstrap_indices with the
    table's seed), method named; the line's and the trends' intervals from 6 fills, the per-f
    parameters' from 8 (MIN_PER_F_FILLS: NaN with 6)."""
    t = fit_coverage.truth("dense")
    q_run, _ = fit_coverage.synthetic_studies("dense", fills, 1, np.random.default_rng(3))
    dims = ("D", "f", "replicate")
    with np.errstate(invalid="ignore"), warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)      # the clogged cells: no mean
        mean = np.nanmean(q_run[0], axis=-1)
    flow = xr.Dataset({"Q_run": (dims, q_run[0]),
                       "Q": (("D", "f"), mean),
                       "Q_ci95": (("D", "f"), np.full(q_run.shape[1:3], 0.01))},
                      coords={"D": t["D"], "f": t["f"], "replicate": np.arange(1, fills + 1)},
                      attrs={"grain_diameter": fit_coverage.d})
    table = fits_table(flow, draws=200, seed=5)
    assert table.attrs["interval_method"] == BOOTSTRAP
    assert table.attrs["interval_min_fills_per_f"] == MIN_PER_F_FILLS == 8
    idx = bootstrap_indices(fills, 200, 5)[None]
    point, boot, _jack, _status = bootstrap_over_fills(t["D"], t["f"], q_run,
                                                       noise_model_sigma(q_run), 200, idx)
    np.testing.assert_allclose(table.Dmin.values, point["Dmin"][0], rtol=1e-9, equal_nan=True)
    for name in ("Dmin_slope", "Dmin_at_f0", "C_ratio"):
        want = t_scaled_percentile_interval(boot[name][0], float(table[name]), fills)
        assert np.isfinite(want).all()
        np.testing.assert_allclose(table[f"{name}_interval"].values, want, rtol=1e-9)
    j = 2
    for name in ("alpha2", "Dmin"):
        want = t_scaled_percentile_interval(boot[name][0][:, j], float(table[name][j]), fills,
                                            MIN_PER_F_FILLS)
        np.testing.assert_allclose(table[f"{name}_interval"].values[j], want, rtol=1e-9)
        assert np.isfinite(want).all() == (fills >= MIN_PER_F_FILLS)
    text = "\n".join(fits_markdown(table, fit_coverage.d))
    assert ("per-f intervals need 8 fills (6 here)" in text) == (fills < MIN_PER_F_FILLS)
    assert ("(no interval)" in text) == (fills < MIN_PER_F_FILLS)


def test_an_unbalanced_study_rests_its_intervals_on_its_fewest_fills():
    """A Stein plan that gave the sizes from 4.8 d 8 fills but the small ones 6 (flowrate.nc's
    n_runs): the per-f intervals at f > 0, whose fits use the small sizes, rest on 6 fills and
    so get none; the line's rest on 6 (its t-factor that of 6 fills, not 8)."""
    t = fit_coverage.truth("dense")
    q_run, _ = fit_coverage.synthetic_studies("dense", 8, 1, np.random.default_rng(3))
    q = q_run[0]
    small = t["D"] < 4.8 * fit_coverage.d
    q[small, :, 6:] = np.nan                    # fills 7 and 8 not run for the small sizes
    runs = np.where(small[:, None], 6.0, 8.0) * np.ones(q.shape[:2])
    dims = ("D", "f", "replicate")
    with np.errstate(invalid="ignore"), warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)
        mean = np.nanmean(q, axis=-1)
    flow = xr.Dataset({"Q_run": (dims, q), "Q": (("D", "f"), mean),
                       "Q_ci95": (("D", "f"), np.full(q.shape[:2], 0.01)),
                       "n_runs": (("D", "f"), runs)},
                      coords={"D": t["D"], "f": t["f"], "replicate": np.arange(1, 9)},
                      attrs={"grain_diameter": fit_coverage.d})
    table = fits_table(flow, draws=200, seed=5)
    assert table.attrs["bootstrap_fills"] == 8
    pos = t["f"] > 0
    assert list(table.interval_fills.values[pos]) == [6, 6, 6]
    assert table.attrs["interval_fills_line"] == 6
    assert np.isnan(table.Dmin_interval.values[pos]).all()
    assert np.isnan(table.C_interval.values[pos]).all()
    idx = bootstrap_indices(8, 200, 5)[None]
    _point, boot, _jack, _status = bootstrap_over_fills(t["D"], t["f"], q[None],
                                                        noise_model_sigma(q[None]), 200, idx)
    want = t_scaled_percentile_interval(boot["Dmin_slope"][0], float(table.Dmin_slope), 6)
    np.testing.assert_allclose(table.Dmin_slope_interval.values, want, rtol=1e-7)
    as_if_8 = t_scaled_percentile_interval(boot["Dmin_slope"][0], float(table.Dmin_slope), 8)
    assert np.diff(want)[0] > 1.05 * np.diff(as_if_8)[0]
    text = "\n".join(fits_markdown(table, fit_coverage.d))
    assert "per-f intervals need 8 fills (6 here)" in text
