"""Shared builders for the physics tests."""
import numpy as np
import pytest

from silostudy.dem.engine import ContactParameters, Engine
from silostudy.dem.walls import WallSet
from silostudy.material import Material

RADIUS = 2.9e-3
DENSITY = 2655.0


def material(e=0.9, mu=0.5, youngs=5e7, nu=0.3, shear=None):
    return Material(youngs, nu, e, mu, DENSITY, shear)


def contact(m: Material) -> ContactParameters:
    return ContactParameters.of(m)


def floor(omega=0.0, r_in=0.0):
    w = WallSet()
    w.add_plate((0.0, 0.0, 0.0), (0.0, 0.0, 1.0), r_in=r_in, omega=omega)
    return w


def engine(pos, m, walls=None, dt=1e-6, gravity=(0.0, 0.0, 0.0), **kw):
    return Engine(pos, RADIUS, DENSITY, contact(m), walls or WallSet(), dt, gravity, **kw)


@pytest.fixture
def rng():
    return np.random.default_rng(12345)
