"""Synthetic discharge records with a known flow rate, for testing the statistics and the workflow.

`synthetic_discharge` writes a record in the layout of discharge.nc (M(t) every record interval,
clogs, attributes) whose grains leave as a doubly stochastic Poisson process: the rate is

    lambda(t) = Q_fill / m * max(0, 1 + a u(t)),   u an Ornstein-Uhlenbeck process (unit variance,
                                                  correlation time tau),

so that the flow is correlated in time and, for a >~ 1, intermittent (the rate sits at zero for
a while, as when arches form and break). `Q_fill = Q (1 + delta)` with delta ~ N(0, fill_spread^2)
drawn from the fill seed alone: runs of the same seed share it, as runs from one fill do. The
known answers are `true_rate(...)` (the ensemble mean Q, over fills) and `fill_rate(...)` (that
fill's own mean rate).
"""
from __future__ import annotations

import math

import numpy as np
import xarray as xr
from scipy import signal, stats

from .silo.record import clogs_from_counts


def clipped_mean(a: float) -> float:
    """E[max(0, 1 + a u)] for u ~ N(0, 1)."""
    if a <= 0:
        return 1.0
    z = 1.0 / a
    return float(stats.norm.cdf(z) + a * stats.norm.pdf(z))


def fill_offset(seed: int, fill_spread: float) -> float:
    """The fill's relative offset delta of its mean rate (depends on the seed only)."""
    return float(np.random.default_rng([int(seed), 7]).normal(scale=fill_spread))


def fill_rate(q: float, seed: int, fill_spread: float) -> float:
    """That fill's expected rate (kg/s), Q (1 + delta): what one run's within-run interval is
    about (the ensemble mean over fills is Q itself)."""
    return q * (1.0 + fill_offset(seed, fill_spread))


def synthetic_discharge(q: float, duration: float, *, seed: int = 0, run_seed: int | None = None,
                        record_interval: float = 1e-3, grain_mass: float = 2.7e-4,
                        n_grains: int = 4000, correlation_time: float = 0.02,
                        amplitude: float = 0.3, fill_spread: float = 0.0,
                        orifice_diameter: float = 0.03, rotation_frequency: float = 0.0,
                        clog_time: float = 0.5, stop_fraction: float = 1.0) -> xr.Dataset:
    """A discharge record with ensemble-mean rate `q` (kg/s); see the module docstring.

    `seed` is the fill (it fixes the fill offset), `run_seed` the run's own noise (default: a
    mix of the seed and the (D, f) of the run). Clogs are found as the recorder finds them: no
    grain for `clog_time`; at f = 0 a clog ends the run.
    """
    if run_seed is None:
        run_seed = hash((int(seed), round(orifice_diameter * 1e6), round(rotation_frequency * 1e6)))
    rng = np.random.default_rng([abs(run_seed) % (2 ** 32), 11])
    n = int(round(duration / record_interval))
    phi = math.exp(-record_interval / correlation_time)
    e = rng.normal(size=n) * math.sqrt(1.0 - phi * phi)
    e[0] = rng.normal()
    u = signal.lfilter([1.0], [1.0, -phi], e)
    q_fill = q * (1.0 + fill_offset(seed, fill_spread))
    lam = q_fill / grain_mass * record_interval / clipped_mean(amplitude)
    counts = rng.poisson(lam * np.clip(1.0 + amplitude * u, 0.0, None))
    left = np.concatenate([[0], np.cumsum(counts)])
    stop = int(stop_fraction * n_grains)
    left = np.minimum(left, n_grains)
    t = np.arange(n + 1) * record_interval
    status, end_index = "finished", n
    full = np.nonzero(left >= stop)[0]
    if len(full):
        status, end_index = "emptied", int(full[0])
    # clogs as the recorder sees them: no grain for clog_time; at f = 0 the first one ends the run
    starts, ends, end_index, clogged = clogs_from_counts(t, left, clog_time, end_index,
                                                         rotation_frequency == 0.0)
    if clogged:
        status = "clogged"
    t, left = t[:end_index + 1], left[:end_index + 1]
    return xr.Dataset(
        {"discharged_mass": ("time", left * grain_mass, {"units": "kg"}),
         "grains_in_silo": ("time", (n_grains - left).astype(np.int64), {"units": "1"}),
         "clog_start": ("clog", np.array(starts, dtype=float), {"units": "s"}),
         "clog_end": ("clog", np.array(ends, dtype=float), {"units": "s"})},
        coords={"time": ("time", t, {"units": "s"})},
        attrs={"total_mass": n_grains * grain_mass, "n_grains": n_grains,
               "grain_diameter": 5.8e-3, "orifice_diameter": orifice_diameter,
               "rotation_frequency": rotation_frequency, "seed": int(seed), "status": status,
               "record_interval": record_interval, "duration": duration,
               "synthetic": f"Q = {q} kg/s, tau = {correlation_time} s, a = {amplitude}, "
                            f"fill spread {fill_spread}"})
