"""The paper's findings, checked: one row per claim with its statistic, 95% interval and verdict.

Verdicts are `reproduced`, `contradicted` or `not resolved`, each decided by the rule written in
the row (thresholds stated there). A claim over several orifices is reproduced when it is
reproduced at each, contradicted when it is contradicted at one, and not resolved otherwise.
Intervals from a single fill (within-run) never decide: they cover that fill's runs only, so such
a row stays `not resolved` and says why. Bootstrap intervals decide from 3 fills on.

The claims (silostudy's reading of the paper's text, ../shared/paper.txt):
 1. At f = 0, clogs are permanent when D/d < 4.8.
 2. For D <= 3.3 d, Q rises strongly with f.
 3. For D > 3.3 d, Q(f) has a minimum at an intermediate f, about 5% below Q(1 Hz).
 4. C of Eq. (1) is constant in f, while alpha1 and alpha2 change monotonically.
 5. Dmin(f) falls with f, and Dmin(0) comes out near 1.52 d.
 6. The orifice momentum <P_z> is non-monotonic in f, and driven by phi rather than by V_z.
 7. <p_k> rises monotonically with f for small orifices; for large ones it has a minimum near 95%
    of its 1 Hz value.
 8. Funnel flow at f = 0 becomes mass flow as f grows (silostudy.reduce.cgfields' mass-flow index).
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
import xarray as xr

from .contrasts import contrast_of
from ..regime import BEYOND
from .intervals import (NAN_ESTIMATE, REPLICATES, Estimate, bounds_exclude, bounds_text,
                        clopper_pearson, interval_text, replicate_interval)

REPRODUCED, CONTRADICTED, UNRESOLVED = "reproduced", "contradicted", "not resolved"

CLAIMS = {
    1: "At f = 0, clogs are permanent when D/d < 4.8",
    2: "For D <= 3.3 d, Q rises strongly with f",
    3: "For D > 3.3 d, Q(f) has a minimum at an intermediate f, about 5% below Q(1 Hz)",
    4: "C of Eq. (1) is constant in f, while alpha1 and alpha2 change monotonically",
    5: "Dmin(f) falls with f, and Dmin(0) is near 1.52 d",
    6: "The orifice momentum <P_z> is non-monotonic in f, driven by phi rather than V_z",
    7: "<p_k> rises monotonically with f for small D; for large D it has a minimum near 95% of "
       "its 1 Hz value",
    8: "Funnel flow at f = 0 becomes mass flow as f grows",
}
#: thresholds of the rules, in one place
CLOG_PERMANENT_BELOW = 4.8      # D / d (claim 1)
CLOG_MAJORITY = 0.5             # "clogs for good" = in more than half of the fills
SMALL_ORIFICE = 3.3             # D / d (claims 2 and 3)
STRONG_RISE = 0.10              # claim 2: Q(f_low) at least 10% below Q(1 Hz)
DIP_DEPTH = 0.05                # claims 3 and 7: the paper's ~5% minimum
C_CONSTANT = 0.10               # claim 4: C(f) within +-10% of C at the lowest fitted f
PAPER_DMIN0 = 1.52              # claim 5, in d
PK_SMALL, PK_LARGE = 4.0, 4.8   # claim 7: small D/d < 4, large D/d >= 4.8 (the paper's Fig. 11)


@dataclass
class Finding:
    claim: int
    statistic: str
    estimate: Estimate
    verdict: str
    rule: str
    detail: str = ""
    parts: list[str] = field(default_factory=list)
    #: the statistic's 95% interval where it is not value +- estimate.half_width (Clopper-
    #: Pearson, a bootstrap's percentiles): the table's ci95_low and ci95_high; the estimate
    #: then carries the larger of its two distances from the value
    bounds: tuple[float, float] | None = None


def _decided(est: Estimate, min_fills: int = 2) -> str | None:
    """Why an estimate cannot decide a verdict, or None when it can."""
    if not np.isfinite(est.half_width):
        return "no interval"
    if est.method != REPLICATES and not est.method.startswith("bootstrap over"):
        return "one fill: within-run interval only"
    if est.n < min_fills:
        return f"{est.n} fills (needs {min_fills})"
    return None


def _combine(verdicts: list[str]) -> str:
    if not verdicts:
        return UNRESOLVED
    if CONTRADICTED in verdicts:
        return CONTRADICTED
    return REPRODUCED if all(v == REPRODUCED for v in verdicts) else UNRESOLVED


def _fmt(est: Estimate, pct: bool = True) -> str:
    return interval_text(est.value, est.half_width, n=est.n, percent=pct, missing="n/a")


def _fmt_bounds(est: Estimate, lo: float, hi: float, pct: bool = True, scale: float = 1.0) -> str:
    """'+6.9% [-25.9, +83.3] (n = 3)': the value with an interval not symmetric about it."""
    return bounds_text(est.value, lo, hi, n=est.n, percent=pct, scale=scale, missing="n/a")


def _per_replicate(table: xr.Dataset, var: str, D: float, f: float) -> np.ndarray:
    return table[var].sel(D=D, f=f).values


def _contrast(table, var, D, f, f_ref, kind="ratio") -> Estimate:
    """Paired contrast from per-replicate values; with one fill, from the within-run intervals
    (`var`_ci95) when the table has them (shown, but never deciding)."""
    if f_ref not in table.f.values or f not in table.f.values:
        return NAN_ESTIMATE
    w = f"{var}_ci95"
    within = (lambda g: _per_replicate(table, w, D, g)) if w in table else (lambda g: None)
    return contrast_of(_per_replicate(table, var, D, f), _per_replicate(table, var, D, f_ref),
                       within(f), within(f_ref), kind=kind)


# ----------------------------------------------------------------------------------- claims
def claim1(flow: xr.Dataset, d: float) -> Finding:
    if 0.0 not in flow.f.values:
        return Finding(1, "clogged fraction at f = 0", NAN_ESTIMATE, UNRESOLVED, "", "no f = 0 runs")
    rule = (f"reproduced if, at f = 0, more than {CLOG_MAJORITY:.0%} of fills clog for good at "
            f"every D/d < {CLOG_PERMANENT_BELOW} and fewer at every D/d >= {CLOG_PERMANENT_BELOW} "
            "(Clopper-Pearson 95% intervals on the side); contradicted if an interval lies on the "
            "wrong side")
    verdicts, parts = [], []
    weakest, bounds = None, None
    for D in flow.D.values:
        cell = flow.sel(D=D, f=0.0)
        n = int(cell.n_runs)
        if n == 0:
            continue
        k = int(round(float(cell.clogged_fraction) * n))
        lo, hi = clopper_pearson(k, n)
        small = D / d < CLOG_PERMANENT_BELOW
        if small:
            v = REPRODUCED if lo > CLOG_MAJORITY else CONTRADICTED if hi < CLOG_MAJORITY else UNRESOLVED
        else:
            v = REPRODUCED if hi < CLOG_MAJORITY else CONTRADICTED if lo > CLOG_MAJORITY else UNRESOLVED
        verdicts.append(v)
        parts.append(f"D = {D / d:.2f} d: {k}/{n} clogged [{lo:.2f}, {hi:.2f}] -> {v}")
        if small and (bounds is None or lo < bounds[0]):
            weakest = Estimate(k / n, max(k / n - lo, hi - k / n), n, "Clopper-Pearson")
            bounds = (lo, hi)
    stat = weakest or NAN_ESTIMATE
    return Finding(1, f"clogged fraction at f = 0, smallest among D/d < {CLOG_PERMANENT_BELOW}",
                   stat, _combine(verdicts), rule, "; ".join(parts), parts, bounds)


def flows_at_f0(flow: xr.Dataset, D: float) -> bool:
    """D keeps flowing at f = 0: it does not clog for good in most fills there (claim 1's rule);
    an orifice that does has no Q(0) or fields at f = 0 to compare with."""
    if 0.0 not in flow.f.values or D not in flow.D.values:
        return False
    frac = float(flow.clogged_fraction.sel(D=D, f=0.0))
    return bool(np.isfinite(frac) and frac <= CLOG_MAJORITY)


def _f_low(freqs) -> float | None:
    inner = [f for f in freqs if 0.0 < f < 1.0]
    return min(inner) if inner else None


def claim2(flow: xr.Dataset, d: float) -> Finding:
    f_low = _f_low(flow.f.values)
    rule = (f"per D <= {SMALL_ORIFICE} d, c = Q(f_low) / Q(1 Hz) - 1 paired by fill at the lowest "
            f"f > 0: reproduced if c < -{STRONG_RISE:.0%} resolved (interval below it), "
            f"contradicted if c > -{STRONG_RISE:.0%} resolved")
    small = [D for D in flow.D.values if D / d <= SMALL_ORIFICE]
    if f_low is None or 1.0 not in flow.f.values or not small:
        return Finding(2, "Q(f_low) / Q(1 Hz) - 1", NAN_ESTIMATE, UNRESOLVED, rule,
                       "needs D <= 3.3 d and 0 < f < 1 Hz and 1 Hz in the sweep")
    verdicts, parts, stats = [], [], []
    for D in small:
        c = _contrast(flow, "Q_run", D, f_low, 1.0)
        why = _decided(c)
        if why:
            v = UNRESOLVED
        else:
            v = REPRODUCED if c.high < -STRONG_RISE else CONTRADICTED if c.low > -STRONG_RISE \
                else UNRESOLVED
        verdicts.append(v)
        stats.append(c)
        parts.append(f"D = {D / d:.2f} d, f_low = {f_low:g} Hz: {_fmt(c)} -> {v}"
                     + (f" ({why})" if why else ""))
    stat = max(stats, key=lambda e: e.high if np.isfinite(e.high) else np.inf)
    return Finding(2, f"Q({f_low:g} Hz) / Q(1 Hz) - 1, weakest D <= {SMALL_ORIFICE} d", stat,
                   _combine(verdicts), rule, "; ".join(parts), parts)


def _minimum(table, var, D, freqs, depth, kind_label) -> tuple[str, Estimate, str, float]:
    """Sub-verdict for 'X(f) has a minimum at an intermediate f, ~depth below X(1 Hz)' at D:
    (verdict, X(f*) / X(1 Hz) - 1, detail, f*) with f* the intermediate f of lowest mean."""
    inner = [f for f in freqs if 0.0 < f < 1.0]
    if not inner or 0.0 not in freqs or 1.0 not in freqs:
        return UNRESOLVED, NAN_ESTIMATE, "needs f = 0, 0 < f < 1 and f = 1 Hz", math.nan
    means = [np.nanmean(_per_replicate(table, var, D, f)) for f in inner]
    f_star = inner[int(np.nanargmin(means))] if np.any(np.isfinite(means)) else inner[0]
    c1 = _contrast(table, var, D, f_star, 1.0)
    c0 = _contrast(table, var, D, f_star, 0.0)
    why = _decided(c1) or _decided(c0)
    if why:
        return (UNRESOLVED, c1, f"f* = {f_star:g} Hz: vs 1 Hz {_fmt(c1)}, vs 0 {_fmt(c0)} ({why})",
                f_star)
    if c1.high < 0 and c0.high < 0:
        v = REPRODUCED
    else:
        # no minimum of at least half the claimed depth at any intermediate f
        v = CONTRADICTED
        for f in inner:
            a, b = _contrast(table, var, D, f, 1.0), _contrast(table, var, D, f, 0.0)
            if not (a.low > -0.5 * depth or b.low > 0):
                v = UNRESOLVED
                break
    return v, c1, (f"f* = {f_star:g} Hz: {kind_label}(f*) / {kind_label}(1 Hz) - 1 = {_fmt(c1)}, "
                   f"/ {kind_label}(0) - 1 = {_fmt(c0)} -> {v}"), f_star


def _minimum_rule(name: str, depth: float) -> str:
    return (f"at the intermediate f* with the lowest mean: reproduced if {name}(f*) is below both "
            f"{name}(0) and {name}(1 Hz), resolved (paired by fill); contradicted if at every "
            f"intermediate f, {name}(f) is resolved above {name}(0), or resolved less than "
            f"{0.5 * depth:.1%} below {name}(1 Hz) (half the claimed depth); the depth is "
            f"compared with the claimed {depth:.0%}")


def claim3(flow: xr.Dataset, d: float) -> Finding:
    rule = (f"per D > {SMALL_ORIFICE} d that keeps flowing at f = 0 (one that clogs for good in "
            "most fills there has no Q(0): claim 1), " + _minimum_rule("Q", DIP_DEPTH))
    large = [D for D in flow.D.values if D / d > SMALL_ORIFICE and flows_at_f0(flow, D)]
    verdicts, parts, stats = [], [], []
    for D in large:
        v, c1, text, _ = _minimum(flow, "Q_run", D, list(flow.f.values), DIP_DEPTH, "Q")
        verdicts.append(v)
        stats.append(c1)
        parts.append(f"D = {D / d:.2f} d, {text}")
    stat = min(stats, key=lambda e: e.value if np.isfinite(e.value) else np.inf) if stats \
        else NAN_ESTIMATE
    return Finding(3, "Q(f*) / Q(1 Hz) - 1 at the deepest large D", stat, _combine(verdicts),
                   rule, "; ".join(parts) or "no D > 3.3 d", parts)


def _bootstrap_estimate(fits: xr.Dataset, name: str, reps: int) -> Estimate:
    if name not in fits:
        return NAN_ESTIMATE
    v = float(fits[name])
    lo, hi = _bounds(fits, name)
    half = max(v - lo, hi - v) if np.isfinite(lo) and np.isfinite(hi) else math.nan
    return Estimate(v, half, reps, str(fits.attrs.get("interval_method", "none")))


def claim4(fits: xr.Dataset, reps: int) -> Finding:
    rule = (f"C(f_max) / C(f_min) - 1 over the fitted f > 0 (bootstrap over fills): reproduced if "
            f"its interval lies within +-{C_CONSTANT:.0%} and the trends of alpha1 and alpha2 with "
            f"f are resolved; contradicted if the interval lies wholly outside +-{C_CONSTANT:.0%}")
    c = _bootstrap_estimate(fits, "C_ratio", reps)
    a1 = _bootstrap_estimate(fits, "alpha1_slope", reps)
    a2 = _bootstrap_estimate(fits, "alpha2_slope", reps)
    why = _decided(c, 3)
    lo, hi = _bounds(fits, "C_ratio")
    a1_bounds, a2_bounds = _bounds(fits, "alpha1_slope"), _bounds(fits, "alpha2_slope")
    if why:
        v = UNRESOLVED
    elif lo > C_CONSTANT or hi < -C_CONSTANT:
        v = CONTRADICTED
    elif (lo >= -C_CONSTANT and hi <= C_CONSTANT and bounds_exclude(*a1_bounds)
          and bounds_exclude(*a2_bounds)):
        v = REPRODUCED
    else:
        v = UNRESOLVED
    detail = (f"C ratio {_fmt_bounds(c, lo, hi)}; alpha1 slope "
              f"{_fmt_bounds(a1, *a1_bounds, pct=False)} Hz-1; alpha2 slope "
              f"{_fmt_bounds(a2, *a2_bounds, pct=False, scale=1e3)} mm Hz-1"
              + (f" ({why})" if why else ""))
    return Finding(4, "C(f_max) / C(f_min) - 1", c, v, rule, detail, bounds=(lo, hi))


def _bounds(fits: xr.Dataset, name: str) -> tuple[float, float]:
    if f"{name}_interval" not in fits:
        return math.nan, math.nan
    lo, hi = fits[f"{name}_interval"].values
    return float(lo), float(hi)


def claim5(fits: xr.Dataset, reps: int, d: float) -> Finding:
    rule = ("slope of the straight line through Dmin(f), f > 0 (bootstrap over fills): reproduced "
            "if its interval lies below 0, contradicted if above 0; Dmin(0) is reported against "
            f"the paper's {PAPER_DMIN0} d")
    s = _bootstrap_estimate(fits, "Dmin_slope", reps)
    lo, hi = _bounds(fits, "Dmin_slope")
    why = _decided(s, 3)
    v = UNRESOLVED if why else REPRODUCED if hi < 0 else CONTRADICTED if lo > 0 else UNRESOLVED
    d0 = float(fits.get("Dmin_at_f0", np.nan)) / d
    d0_lo, d0_hi = (b / d for b in _bounds(fits, "Dmin_at_f0"))
    inside = d0_lo <= PAPER_DMIN0 <= d0_hi if np.isfinite(d0_lo) else False
    detail = (f"slope {s.value / d:+.2f} d/Hz [{lo / d:+.2f}, {hi / d:+.2f}]; Dmin(0) = "
              f"{d0:.2f} d [{d0_lo:.2f}, {d0_hi:.2f}], "
              f"{'contains' if inside else 'excludes'} the paper's {PAPER_DMIN0} d"
              + (f" ({why})" if why else ""))
    return Finding(5, "slope of Dmin(f) (m/Hz)", s, v, rule, detail, bounds=(lo, hi))


def claim6(cg: xr.Dataset | None, flow: xr.Dataset, d: float) -> Finding:
    rule = ("per snapshot orifice with D > 3.3 d that keeps flowing at f = 0: the flux -<P_z> "
            "over r < D/2 at z = 0, " + _minimum_rule("|P_z|", DIP_DEPTH) + "; and driven by "
            "phi: |phi(f*) / phi(1 Hz) - 1| - |V_z(f*) / V_z(1 Hz) - 1| > 0 resolved (reproduced "
            "needs both); contradicted by the minimum rule or if the V_z change is resolved the "
            "larger")
    if cg is None:
        return Finding(6, "<P_z> contrast", NAN_ESTIMATE, UNRESOLVED, rule, "no snapshot runs")
    # P_z < 0 (downwards): the flux through the orifice is -P_z
    flux = cg.assign(orifice_flux_run=-cg["orifice_momentum_z_mean_run"])
    verdicts, parts, stats = [], [], []
    freqs = list(cg.f.values)
    inner = [f for f in freqs if 0.0 < f < 1.0]
    for D in cg.D.values:
        if D / d <= SMALL_ORIFICE or not inner or 0.0 not in freqs or 1.0 not in freqs \
                or not flows_at_f0(flow, D):
            continue
        if not np.isfinite(flux["orifice_flux_run"].sel(D=D).values).any():
            continue
        v_min, c1, text, f_star = _minimum(flux, "orifice_flux_run", D, freqs, DIP_DEPTH, "|P_z|")
        phi = _per_replicate(cg, "orifice_volume_fraction_mean_run", D, f_star) / \
            _per_replicate(cg, "orifice_volume_fraction_mean_run", D, 1.0) - 1.0
        vz = _per_replicate(cg, "orifice_velocity_z_mean_run", D, f_star) / \
            _per_replicate(cg, "orifice_velocity_z_mean_run", D, 1.0) - 1.0
        share = replicate_interval(np.abs(phi) - np.abs(vz))
        why = _decided(share)
        if v_min == CONTRADICTED or (not why and share.high < 0):
            v = CONTRADICTED
        elif v_min == REPRODUCED and not why and share.low > 0:
            v = REPRODUCED
        else:
            v = UNRESOLVED
        verdicts.append(v)
        stats.append(c1)
        parts.append(f"D = {D / d:.2f} d, {text}; |dphi| - |dV_z| {_fmt(share)} -> {v}"
                     + (f" ({why})" if why else ""))
    stat = stats[0] if stats else NAN_ESTIMATE
    return Finding(6, "|P_z|(f*) / |P_z|(1 Hz) - 1 at the orifice", stat, _combine(verdicts), rule,
                   "; ".join(parts) or "no large snapshot orifice with f = 0, 0 < f < 1, 1 Hz",
                   parts)


def claim7(cg: xr.Dataset | None, flow: xr.Dataset, d: float) -> Finding:
    rule = (f"small D/d < {PK_SMALL}: every step up in f raises <p_k>, resolved (paired; from "
            "f = 0 only where D keeps flowing there); large "
            f"D/d >= {PK_LARGE}: " + _minimum_rule("p_k", DIP_DEPTH) + "; contradicted if a step "
            "lowers <p_k> at a small D, resolved, or by the minimum rule at a large D")
    if cg is None:
        return Finding(7, "<p_k> contrasts", NAN_ESTIMATE, UNRESOLVED, rule, "no snapshot runs")
    verdicts, parts, stats = [], [], []
    for D in cg.D.values:
        freqs = sorted(f for f in cg.f.values if f > 0.0 or flows_at_f0(flow, D))
        if D / d < PK_SMALL:
            steps = [_contrast(cg, "kinetic_pressure_run", D, a, b) for a, b in
                     zip(freqs[:-1], freqs[1:])]
            whys = [_decided(s) for s in steps]
            if any(whys) or not steps:
                v = UNRESOLVED
            elif all(s.high < 0 for s in steps):
                v = REPRODUCED
            elif any(s.low > 0 for s in steps):
                v = CONTRADICTED
            else:
                v = UNRESOLVED
            verdicts.append(v)
            stats.extend(steps)
            parts.append(f"D = {D / d:.2f} d (small): p_k(f_i) / p_k(f_i+1) - 1 = "
                         + ", ".join(_fmt(s) for s in steps) + f" -> {v}")
        elif D / d >= PK_LARGE and flows_at_f0(flow, D):
            v, c1, text, _ = _minimum(cg, "kinetic_pressure_run", D, freqs, DIP_DEPTH, "p_k")
            verdicts.append(v)
            stats.append(c1)
            parts.append(f"D = {D / d:.2f} d (large), {text}")
    stat = stats[0] if stats else NAN_ESTIMATE
    return Finding(7, "<p_k> contrasts", stat, _combine(verdicts), rule,
                   "; ".join(parts) or "no snapshot orifices", parts)


def claim8(cg: xr.Dataset | None, flow: xr.Dataset, d: float) -> Finding:
    rule = ("mass-flow index (downward speed near the wall over that on the axis, "
            "silostudy.reduce.cgfields): I(f_max) - I(0) paired by fill at every snapshot orifice "
            "that keeps flowing at f = 0; reproduced if > 0 resolved at each, contradicted if < 0 "
            "resolved at one")
    if cg is None or 0.0 not in cg.f.values:
        return Finding(8, "I(f_max) - I(0)", NAN_ESTIMATE, UNRESOLVED, rule, "no f = 0 snapshots")
    f_max = float(max(cg.f.values))
    verdicts, parts, stats = [], [], []
    for D in [D for D in cg.D.values if flows_at_f0(flow, D)]:
        c = _contrast(cg, "mass_flow_index_run", D, f_max, 0.0, kind="difference")
        why = _decided(c)
        v = UNRESOLVED if why else REPRODUCED if c.low > 0 else CONTRADICTED if c.high < 0 \
            else UNRESOLVED
        i0 = np.nanmean(_per_replicate(cg, "mass_flow_index_run", D, 0.0))
        verdicts.append(v)
        stats.append(c)
        parts.append(f"D = {D / d:.2f} d: I(0) = {i0:.2f}, I({f_max:g} Hz) - I(0) = "
                     f"{_fmt(c, False)} -> {v}" + (f" ({why})" if why else ""))
    stat = min(stats, key=lambda e: e.low if np.isfinite(e.low) else np.inf) if stats \
        else NAN_ESTIMATE
    return Finding(8, f"mass-flow index I({f_max:g} Hz) - I(0)", stat, _combine(verdicts), rule,
                   "; ".join(parts), parts)


def findings_table(flow: xr.Dataset, fits: xr.Dataset, cg: xr.Dataset | None = None
                   ) -> xr.Dataset:
    """tables/findings.nc: one row per claim (see the module docstring).

    A row whose inputs hold a run beyond the accuracy limit (silostudy.regime: impacts that make
    dt / t_c larger than the accurate limit) is marked `beyond_accuracy`; claims 1-5 rest on the
    flow-rate table, 6-8 on the coarse-grained one."""
    d = float(flow.attrs["grain_diameter"])
    beyond = [flow.attrs.get("regime_accuracy") == BEYOND] * 5 + \
        [cg is not None and cg.attrs.get("regime_accuracy") == BEYOND] * 3
    reps = int(np.isfinite(flow.Q_run).any(dim=("D", "f")).sum())
    rows = [claim1(flow, d), claim2(flow, d), claim3(flow, d), claim4(fits, reps),
            claim5(fits, reps, d), claim6(cg, flow, d), claim7(cg, flow, d), claim8(cg, flow, d)]
    ds = xr.Dataset(
        {"claim_text": ("claim", [CLAIMS[r.claim] for r in rows]),
         "statistic": ("claim", [r.statistic for r in rows]),
         "value": ("claim", [r.estimate.value for r in rows], {"units": "1"}),
         "ci95_low": ("claim", [r.bounds[0] if r.bounds else r.estimate.low for r in rows],
                      {"units": "1"}),
         "ci95_high": ("claim", [r.bounds[1] if r.bounds else r.estimate.high for r in rows],
                       {"units": "1"}),
         "n_fills": ("claim", [r.estimate.n for r in rows], {"units": "1"}),
         "interval_method": ("claim", [r.estimate.method for r in rows]),
         "verdict": ("claim", [r.verdict for r in rows]),
         "rule": ("claim", [r.rule for r in rows]),
         "detail": ("claim", [r.detail for r in rows]),
         "beyond_accuracy": ("claim", np.array(beyond, dtype=int),
                             {"units": "1", "long_name": "1: rests on a run beyond the accuracy "
                                                         "limit"})},
        coords={"claim": ("claim", [r.claim for r in rows],
                          {"units": "1", "long_name": "claim number (module docstring)"})},
        attrs={"verdicts": ", ".join(f"{r.claim}: {r.verdict}" for r in rows),
               "replicates": reps, "grain_diameter": d,
               **{k: v for k, v in flow.attrs.items() if k.startswith("regime_")}})
    return ds
