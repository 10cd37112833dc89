"""The flowing rule and every interval the tables report, in one place.

Flowing rule. A discharge record M(t) flows at time t when t >= `skip` (the opening transient is
over), the discharged mass is at most `max_fraction` of the total (the bed is still deep enough),
and t lies in no clog (from the last grain before it until the next grain after it, or the end).
The flow-rate reducer and the coarse-graining reducer both ask `flowing_at`.

Intervals (all 95%, two-sided; see ../shared/STATISTICS.md of the project for the background):

- between replicates (independent fills): mean +- t(0.975, n - 1) s / sqrt(n), n >= 2;
- within one run: the mean of a correlated series by blocking (Flyvbjerg and Petersen,
  J. Chem. Phys. 91, 461, 1989): the series is halved into block means again and again; the
  error of the mean rises with the block length until the blocks decorrelate, then plateaus; it
  is read at the curve's maximum over the levels that keep at least MIN_BLOCKS blocks, with t of
  (blocks - 1) degrees of freedom. Such an interval covers the rate of *that fill* only (the
  spread between fills is not in it), and only when the run is long against the flow's
  correlation time: intermittent flow at small orifices needs replicates;
- paired contrasts: per replicate r the ratio x_r / y_r - 1 of two settings that start from the
  same fill, then the replicate interval of those ratios (the fill's own effect cancels);
- proportions (clogged runs): Clopper-Pearson;
- Stein's two-stage rule for how many replicates a half-width needs.

Every interval is an `Estimate`, which names its method and its sample size.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import xarray as xr
from scipy import stats

#: method names written into the tables
REPLICATES = "replicates"
WITHIN_RUN = "within-run blocking"
NONE = "none"


@dataclass(frozen=True)
class FlowingRule:
    """When a discharge record counts as flowing (s, fraction of the total mass, s)."""

    skip: float = 0.1
    max_fraction: float = 0.8
    #: a run whose flowing part is shorter than this has no flow rate of its own
    min_flowing_time: float = 0.1

    @classmethod
    def of(cls, settings: dict | None) -> "FlowingRule":
        """From a config's `flowrate` mapping (unknown keys are the schema's business)."""
        s = settings or {}
        return cls(**{k: float(s[k]) for k in ("skip", "max_fraction", "min_flowing_time")
                      if k in s})


def flowing_at(run: xr.Dataset, times, rule: FlowingRule) -> np.ndarray:
    """Whether the record `run` (discharge.nc) flows at each of `times` (s)."""
    t = np.atleast_1d(np.asarray(times, dtype=float))
    total = float(run.attrs["total_mass"])
    m = np.interp(t, run.time.values, run.discharged_mass.values)
    ok = (t >= rule.skip) & (m <= rule.max_fraction * total + 1e-15)
    t_last = float(run.time.values[-1]) if run.sizes.get("time", 0) else 0.0
    for start, end in zip(run.clog_start.values, run.clog_end.values):
        stop = max(t_last, float(t.max(initial=0.0))) + 1.0 if np.isnan(end) else end
        ok &= ~((t > start) & (t < stop))
    return ok


def flowing_increments(run: xr.Dataset, rule: FlowingRule) -> tuple[np.ndarray, np.ndarray]:
    """(dM (kg), dt (s)) of the record intervals whose both ends flow, in time order.

    A final interval shorter than the record interval (a run cut off between records) is left
    out, so that the increments are equally long and their rates have equal weight.
    """
    t = run.time.values
    m = run.discharged_mass.values
    if len(t) < 2:
        return np.zeros(0), np.zeros(0)
    ok = flowing_at(run, t, rule)
    keep = ok[:-1] & ok[1:]
    dt = np.diff(t)
    step = float(np.median(dt))
    keep &= dt > 0.999 * step
    return np.diff(m)[keep], dt[keep]


@dataclass(frozen=True)
class Estimate:
    """A value with the half-width of its 95% interval, the sample size and the method."""

    value: float
    half_width: float
    n: int
    method: str

    @property
    def low(self) -> float:
        return self.value - self.half_width

    @property
    def high(self) -> float:
        return self.value + self.half_width

    def excludes(self, x: float = 0.0) -> bool:
        """True when the whole interval lies on one side of x (the difference from x resolves)."""
        return bounds_exclude(self.low, self.high, x)


def bounds_exclude(low: float, high: float, x: float = 0.0) -> bool:
    """True when the interval [low, high] (finite) lies wholly on one side of x; for intervals
    not symmetric about their value (Clopper-Pearson, a bootstrap's percentiles) too."""
    return bool(np.isfinite(low) and np.isfinite(high) and (low > x or high < x))


NAN_ESTIMATE = Estimate(math.nan, math.nan, 0, NONE)


def interval_text(value: float, half: float, n: int | None = None, percent: bool = True,
                  missing: str = "-") -> str:
    """'+1.3% [+0.1, +2.5]' (with ' (n = 3)' when n is given); 'value (no interval)' without a
    finite half-width; `missing` without a value. The one format of the tables' intervals."""
    return bounds_text(value, value - half, value + half, n, percent, missing=missing)


def bounds_text(value: float, low: float, high: float, n: int | None = None, percent: bool = True,
                scale: float = 1.0, missing: str = "-") -> str:
    """interval_text's format for an interval [low, high] not symmetric about the value
    (without `percent`, the numbers times `scale`)."""
    if not np.isfinite(value):
        return missing
    k, unit = (100.0, "%") if percent else (scale, "")
    if not (np.isfinite(low) and np.isfinite(high)):
        return f"{k * value:+.1f}{unit} (no interval)"
    text = f"{k * value:+.1f}{unit} [{k * low:+.1f}, {k * high:+.1f}]"
    return text if n is None else f"{text} (n = {n})"


def resolution(value: float, half: float) -> str:
    """'resolved' when the 95% interval excludes 0, else 'not resolved' ('no interval')."""
    if not (np.isfinite(value) and np.isfinite(half)):
        return "no interval"
    return "resolved" if abs(value) > half else "not resolved"


def bounds_resolution(low: float, high: float) -> str:
    """resolution() for an interval [low, high] not symmetric about its value."""
    if not (np.isfinite(low) and np.isfinite(high)):
        return "no interval"
    return "resolved" if bounds_exclude(low, high) else "not resolved"


def t95(n: int) -> float:
    """t(0.975, n - 1): the 95% two-sided Student factor for a mean of n values."""
    return float(stats.t.ppf(0.975, n - 1)) if n >= 2 else math.inf


def replicate_interval(values) -> Estimate:
    """Mean of the finite values and its t interval (NaN half-width below 2 values)."""
    v = np.asarray(values, dtype=float)
    v = v[np.isfinite(v)]
    n = len(v)
    if n == 0:
        return NAN_ESTIMATE
    if n == 1:
        return Estimate(float(v[0]), math.nan, 1, REPLICATES)
    return Estimate(float(v.mean()), t95(n) * float(v.std(ddof=1)) / math.sqrt(n), n, REPLICATES)


#: the coarsest blocking level used must still have this many blocks
MIN_BLOCKS = 8


def block_curve(series) -> list[tuple[int, float]]:
    """Flyvbjerg-Petersen blocking: [(blocks, variance of the mean)] for blocks of 1, 2, 4, ...
    values (an odd length drops its last value at each halving); the variance of the mean at a
    level is the unbiased variance of its block means over the number of blocks."""
    y = np.asarray(series, dtype=float)
    out = []
    while len(y) >= 2:
        n = len(y)
        out.append((n, float(y.var(ddof=1)) / n))
        y = 0.5 * (y[0:n - n % 2:2] + y[1:n - n % 2:2])
    return out


def blocking_level(series) -> tuple[int, int, float]:
    """(level, blocks, variance of the mean) read off the blocking curve: its maximum over the
    levels that keep at least MIN_BLOCKS blocks (all levels if the series is shorter).

    The curve rises with the block length while the blocks are correlated and then plateaus; its
    noisy plateau is read at the maximum, the conservative side. Tested for coverage on
    synthetic records (tests/test_intervals.py): automated tests of the lag-1 autocorrelation
    (Jonsson 2018) chose too fine a level for 2 s records of correlated flow and covered 77-90%.
    """
    curve = block_curve(series)
    if not curve:
        return 0, len(np.atleast_1d(series)), math.nan
    usable = [k for k, (n, _) in enumerate(curve) if n >= MIN_BLOCKS] or [0]
    level = max(usable, key=lambda k: curve[k][1])
    return level, curve[level][0], curve[level][1]


def blocking_interval(series) -> Estimate:
    """Mean of a correlated series with its 95% interval from the blocking curve (t with
    blocks - 1 degrees of freedom at the level read)."""
    x = np.asarray(series, dtype=float)
    x = x[np.isfinite(x)]
    if len(x) == 0:
        return NAN_ESTIMATE
    _level, blocks, var_mean = blocking_level(x)
    if blocks < 2 or not np.isfinite(var_mean):
        return Estimate(float(x.mean()), math.nan, blocks, WITHIN_RUN)
    return Estimate(float(x.mean()), t95(blocks) * math.sqrt(var_mean), blocks, WITHIN_RUN)


def ensemble(values: np.ndarray, within: list[Estimate]) -> Estimate:
    """The cell's estimate from per-replicate values: between replicates when >= 2 are finite,
    else the one run's within-run interval."""
    finite = np.isfinite(values)
    if finite.sum() >= 2:
        return replicate_interval(values)
    if finite.sum() == 1:
        return within[int(np.nonzero(finite)[0][0])]
    return NAN_ESTIMATE


def ratio_within(num: Estimate, den: Estimate) -> Estimate:
    """num / den - 1 from two independent within-run estimates (first-order propagation)."""
    if not (np.isfinite(num.value) and np.isfinite(den.value)) or den.value == 0:
        return NAN_ESTIMATE
    c = num.value / den.value
    rel = math.hypot(num.half_width / num.value if num.value else math.nan,
                     den.half_width / den.value)
    return Estimate(c - 1.0, abs(c) * rel, min(num.n, den.n), WITHIN_RUN)


def geometric_interval(ratios) -> tuple[float, float, float, int]:
    """(geometric mean, low, high, n) of positive ratios: the t interval of the mean of their
    logarithms, exponentiated (95%; NaN bounds below 2 finite positive values).

    For speed ratios measured in rounds (two codes' rates in the same spell of a machine): the
    arithmetic mean of per-round ratios a/b lies above a/b's typical value by about the
    variance of the denominators' noise, and does not turn into the mean of b/a's reciprocal;
    the geometric mean does (GM(b/a) = 1 / GM(a/b)), and its interval is exact for log-normal
    noise. The interval is not symmetric about the value."""
    r = np.asarray(ratios, dtype=float)
    r = r[np.isfinite(r) & (r > 0)]
    if len(r) == 0:
        return math.nan, math.nan, math.nan, 0
    est = replicate_interval(np.log(r))
    if not np.isfinite(est.half_width):
        return math.exp(est.value), math.nan, math.nan, est.n
    return math.exp(est.value), math.exp(est.low), math.exp(est.high), est.n


def paired_contrast(num, den) -> Estimate:
    """Mean over replicates of num_r / den_r - 1 (pairs where both are finite and den_r != 0)."""
    a = np.asarray(num, dtype=float)
    b = np.asarray(den, dtype=float)
    ok = np.isfinite(a) & np.isfinite(b) & (b != 0)
    return replicate_interval(a[ok] / b[ok] - 1.0)


#: the plan uses the one-sided 65% upper confidence bound of sigma from the pilot (see below)
SIGMA_QUANTILE = 0.35


def stein_total(s: float, n0: int, half_width: float,
                sigma_quantile: float | None = SIGMA_QUANTILE) -> int:
    """Stein's two-stage rule: replicates in all so that the 95% half-width is `half_width`,
    from the standard deviation `s` of n0 pilot replicates: max(n0, ceil((t s' / h)^2)).

    Stein's fixed-width interval (t(n0 - 1) s / sqrt(n)) has exactly that width. The tables,
    however, recompute the interval from all n replicates (t(n - 1) s_n / sqrt(n)), which then
    reaches h in only 80-87% of cases (n0 = 3-6). With `sigma_quantile` q, s' is the upper bound
    of sigma at confidence 1 - q, s sqrt((n0 - 1) / chi2_q(n0 - 1)): with q = 0.35 the recomputed
    interval reaches h in 93% of cases (4000 trials each for n0 = 3, 4, 6; tests/test_plan.py
    checks >= 90% through the plan). q = None gives Stein's own rule.
    """
    if not (np.isfinite(s) and half_width > 0) or n0 < 2:
        return n0
    if sigma_quantile is not None:
        s = s * math.sqrt((n0 - 1) / stats.chi2.ppf(sigma_quantile, n0 - 1))
    return max(n0, int(math.ceil((t95(n0) * s / half_width) ** 2)))


def clopper_pearson(k: int, n: int) -> tuple[float, float]:
    """Exact 95% interval of a proportion k / n."""
    if n == 0:
        return math.nan, math.nan
    lo = float(stats.beta.ppf(0.025, k, n - k + 1)) if k > 0 else 0.0
    hi = float(stats.beta.ppf(0.975, k + 1, n - k)) if k < n else 1.0
    return lo, hi


def bootstrap_indices(n: int, draws: int, seed: int = 0) -> np.ndarray:
    """(draws, n) indices of whole replicates drawn with replacement (the same draw for every
    cell of a table keeps the pairing by fill)."""
    return np.random.default_rng(seed).integers(0, n, size=(draws, n))


def percentile_interval(samples, centre: float) -> tuple[float, float, float]:
    """(low, high, half-width) of the 2.5-97.5% range of bootstrap `samples` (NaNs dropped);
    the half-width is the larger distance from `centre`."""
    s = np.asarray(samples, dtype=float)
    s = s[np.isfinite(s)]
    if len(s) < 10 or not np.isfinite(centre):
        return math.nan, math.nan, math.nan
    lo, hi = np.percentile(s, [2.5, 97.5])
    return float(lo), float(hi), float(max(centre - lo, hi - centre))


#: the fills a t-scaled bootstrap interval of the Eq. (1) fits needs (below: no interval), on
#: synthetic studies of the measured scatter (benchmarks/fit_coverage.json): the line through
#: Dmin(f), Dmin(0) and claim 4's trends from 6 fills (with 3 and 4 they covered 85-91% at
#: worst; 5 was not swept); the per-f parameters C, alpha1, alpha2 and Dmin(f) from 8 (with 6
#: the per-f Dmin at the lowest f, fed by the intermittent smallest orifice, covered 91.6% on
#: the 7-size grid in 10000 independent studies: a point estimate below 92%)
MIN_BOOTSTRAP_FILLS = 6
MIN_PER_F_FILLS = 8


def t_scaled_percentile_interval(samples, centre: float, n: int,
                                 min_fills: int = MIN_BOOTSTRAP_FILLS) -> tuple[float, float]:
    """The 95% interval of a bootstrap over n fills: the distances of the samples' 2.5 and
    97.5% percentiles from `centre`, each times sqrt(n / (n - 1)) t(0.975, n - 1) / z(0.975).

    A bootstrap over n fills is too narrow by sqrt((n - 1) / n) and its percentiles use the
    normal quantile where Student's t with n - 1 degrees of freedom belongs (the "narrowness
    bias"; Hesterberg, The American Statistician 69, 371 (2015)): for the mean of n normal
    values the scaled interval is the t interval exactly, and for a nonlinear fit it keeps the
    bootstrap's asymmetry (a centre outside the percentile range is kept inside the interval).
    The percentile interval itself under-covered the Eq. (1) fits badly with 3-10 fills
    (benchmarks/fit_coverage.json). NaN below `min_fills` fills or 10 finite samples."""
    s = np.asarray(samples, dtype=float)
    s = s[np.isfinite(s)]
    if n < max(2, min_fills) or len(s) < 10 or not np.isfinite(centre):
        return math.nan, math.nan
    lo, hi = np.percentile(s, [2.5, 97.5])
    k = math.sqrt(n / (n - 1)) * float(stats.t.ppf(0.975, n - 1)) / float(stats.norm.ppf(0.975))
    # a centre outside the percentile range (a biased fit) stays inside its own interval
    return (float(centre - k * max(centre - lo, 0.0)), float(centre + k * max(hi - centre, 0.0)))
