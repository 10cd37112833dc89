"""Stop a run that has gone bad, with the likely cause (plain Python, called between chunks).

A NaN, an overlap above `max_overlap_fraction` of the grain diameter, or a mean kinetic energy per
grain above what the scene can supply means the numerics have broken down (a time step too large
for the stiffness, or grains too fast); the caller writes what it had and exits non-zero.
"""
from __future__ import annotations

import numpy as np


#: the likely cause of a NaN or infinite state, and its cure (the watchdog's and a list build's)
TIME_STEP_ADVICE = ("the time step is very likely too large for the stiffness (reduce time_step "
                    "or youngs_modulus)")


class SimulationError(RuntimeError):
    """The run went bad; the message names the likely cause. The CLI exits with code 3."""


def diagnose(engine, max_overlap_fraction: float = 0.05,
             kinetic_ceiling: float | None = None) -> str | None:
    """None if the state is sane, else what is wrong and why it likely happened."""
    g = engine.g
    d = 2.0 * float(g["radius"].max(initial=0.0))
    where = f"at t = {engine.time:.6g} s (step {engine.step_count})"
    if not (np.all(np.isfinite(g["pos"])) and np.all(np.isfinite(g["vel"]))):
        return f"NaN or infinite positions/velocities {where}: {TIME_STEP_ADVICE}"
    overlap = engine.max_overlap()
    if overlap > max_overlap_fraction * d:
        return (f"overlap of {overlap / d:.1%} of a grain diameter {where} (limit "
                f"{max_overlap_fraction:.0%}): grains too fast or too soft for this time step "
                "(reduce time_step, or raise youngs_modulus)")
    if kinetic_ceiling is not None and engine.n:
        ke = 0.5 * float(np.sum(g["mass"][:, None] * g["vel"] ** 2)) / engine.n
        if ke > kinetic_ceiling:
            return (f"mean kinetic energy per grain {ke:.3g} J {where} exceeds {kinetic_ceiling:.3g}"
                    " J, more than gravity and the walls can supply: energy is rising without "
                    "input, a numerical instability (reduce time_step)")
    return None
