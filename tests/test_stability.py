"""Numerical stability at the extremes: the measured dt limits, and short real runs that must
stay physically sane (energy bounded, overlaps below 1% of d, no NaN, mass conserved)."""
import numpy as np
import pytest

from conftest import RADIUS, engine, material
from silostudy.material import hertz_collision_time
from silostudy.regime import STABILITY_TABLE, dt_limits
from silostudy.scene import scene_from_dict
from silostudy.stability import RATIOS, collision_probe, column_probe
from silostudy.validate import ConfigError


def stable(e, ratio):
    _, overlap = collision_probe(e, ratio)
    col = column_probe(e, ratio)
    grow = 0.01 if e >= 1.0 else 1e-3
    return col["energy_growth"] < grow and col["max_overlap"] < 0.03 and overlap < 0.05


@pytest.mark.parametrize("e", [0.1, 0.5, 0.9])
def test_tabulated_limit_is_stable_and_the_next_rung_is_not(e):
    row = next(r for r in STABILITY_TABLE if r[0] == e)
    limit = row[1]
    assert stable(e, limit)
    above = RATIOS[RATIOS.index(limit) + 1]
    assert not stable(e, above)


@pytest.mark.parametrize("e", [0.3, 0.9])
def test_tabulated_accuracy_limit_keeps_restitution_within_one_percent(e):
    accurate = next(r for r in STABILITY_TABLE if r[0] == e)[2]
    err, _ = collision_probe(e, accurate)
    assert err < 0.01


def scene(**changes):
    doc = {"material": {"youngs_modulus": 5e7, "poisson_ratio": 0.3, "restitution": 0.9,
                        "friction": 0.5, "density": 2655.0},
           "time_step": 1e-5, "duration": 0.01,
           "grains": {"radius": RADIUS, "positions": [[0, 0, 0.01]]}}
    for k, v in changes.items():
        section, _, key = k.partition("__")
        if key:
            doc[section][key] = v
        else:
            doc[section] = v
    return doc


def test_time_step_above_the_measured_limit_is_refused_with_the_range():
    tc = scene_from_dict(scene(material__restitution=0.1, time_step=1e-7)).collision_time()
    limit, _ = dt_limits(0.1)
    with pytest.raises(ConfigError, match=r"time_step.*allowed: at most"):
        scene_from_dict(scene(material__restitution=0.1, time_step=1.1 * limit * tc))
    scene_from_dict(scene(material__restitution=0.1, time_step=0.9 * limit * tc))


def settle_box(e=0.9, mu=0.5, youngs=5e7, dt=None, n=100, t=0.05):
    """n grains dropped in a box onto a floor; returns the engine and its start energy."""
    from silostudy.dem.walls import WallSet
    from silostudy.scene import lattice_packing
    m = material(e=e, mu=mu, youngs=youngs)
    walls = WallSet()
    walls.add_plate((0, 0, 0), (0, 0, 1))
    for axis in (0, 1):
        for sign in (-1, 1):
            p = [0.0, 0.0, 0.0]
            p[axis] = sign * 0.02
            nrm = [0.0, 0.0, 0.0]
            nrm[axis] = -sign
            walls.add_plate(p, nrm)
    pos = lattice_packing(n, [[-0.02, -0.02, 0.0], [0.02, 0.02, 0.05]], RADIUS, seed=2)
    if dt is None:
        dt = 0.02 * hertz_collision_time(m, RADIUS, 1.0)
    eng = engine(pos, m, walls, dt=dt, gravity=(0, 0, -9.81))
    e0 = eng.energies()
    eng.run(int(t / dt))
    return eng, e0


def energy(en):
    return en["kinetic_translational"] + en["kinetic_rotational"] + en["elastic"] + en["potential"]


@pytest.mark.parametrize("kw", [
    dict(youngs=6e9, dt=1e-6),             # the paper's stiffness and time step
    dict(e=0.05, dt=None), dict(e=1.0), dict(mu=0.0), dict(mu=1.0)],
    ids=["Y=3GPa,dt=1e-6", "e=0.05", "e=1", "mu=0", "mu=1"])
def test_short_runs_at_the_extremes_stay_sane(kw):
    if kw.get("e") == 0.05:
        m = material(e=0.05)
        kw["dt"] = 0.004 * hertz_collision_time(m, RADIUS, 1.0)
    eng, e0 = settle_box(**kw)
    en = eng.energies()
    assert np.all(np.isfinite(eng.pos)) and eng.n == 100
    assert energy(en) <= energy(e0) * (1 + 1e-3) + 1e-9   # no energy from nowhere
    assert eng.max_overlap() < 0.01 * 2 * RADIUS


def test_single_grain_and_grains_at_rest_stay_put():
    eng = engine([[0.0, 0.0, 0.05]], material(), dt=1e-5, gravity=(0, 0, 0))
    eng.run(1000)
    assert np.array_equal(eng.pos[0], [0.0, 0.0, 0.05])
    eng = engine([[0.0, 0.0, 0.0], [0.006, 0.0, 0.0], [0.0, 0.006, 0.0]], material(), dt=1e-5,
                 gravity=(0, 0, 0))
    eng.run(1000)
    assert np.array_equal(eng.pos, np.array([[0.0, 0.0, 0.0], [0.006, 0.0, 0.0], [0.0, 0.006, 0.0]]))
