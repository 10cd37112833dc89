"""A real settled bed: the coarse-grained stress balances the weight (the paper's Eqs. 2-6)."""
import os

import numpy as np
import pytest

from silostudy.cg.axisymmetric import AxisymmetricCG, Grid
from silostudy.silo.config import study_from_dict
from silostudy.silo.geometry import silo_walls
from silostudy.silo.protocol import fill, silo_engine

G = 9.81
DOC = {"study": "static",
       "material": {"youngs_modulus": 1e7, "poisson_ratio": 0.3, "restitution": 0.5,
                    "friction": 0.5, "density": 2655.0},
       "grains": {"diameter": 5.8e-3, "count": 2500}, "silo": {"radius": 0.03, "height": 0.3},
       "time_step": 2e-5,
       "fill": {"seeds": [1], "max_time": 3.0, "min_time": 0.5, "settle_kinetic_energy": 1e-10}}


@pytest.fixture(scope="module")
def bed(tmp_path_factory):
    study = study_from_dict(DOC)
    path = tmp_path_factory.mktemp("static") / "fill.nc"
    filled = fill(study, 1, path, log=open(os.devnull, "w"))
    e = silo_engine(study, filled.position.values, filled.velocity.values,
                filled.angular_velocity.values, silo_walls(study.silo_radius), contact_output=True)
    e.run(2000)
    first, second, force, point = e.contacts()
    pos = e.by_id("pos")
    end = np.where((second >= 0)[:, None], pos[np.maximum(second, 0)], point)
    return study, e, pos, first, second, force, end


def test_weight_equals_bottom_force_plus_wall_shear(bed):
    study, e, _, _, second, force, _ = bed
    weight = e.mass.sum() * G
    bottom = force[second == -1, 2].sum()
    lateral = force[second == -2, 2].sum()
    assert bottom > 0.5 * weight and lateral > 0.0   # the wall carries part of the weight (Janssen)
    assert bottom + lateral == pytest.approx(weight, rel=0.01)


def test_static_momentum_balance_in_the_bulk(bed):
    """d sigma_zz/dz + (1/r) d(r sigma_zr)/dr = rho g (tension-positive sigma = sigma_c + sigma_k):
    RMS residual below 5% of rho g and mean residual below 1% in the bulk (centred differences on
    a grid of spacing ~ w/3 are the main error)."""
    study, e, pos, first, _, force, end = bed
    top = float(np.quantile(pos[:, 2], 0.95))
    grid = Grid.uniform(study.silo_radius, 0.0, top, 90, 180)
    cg = AxisymmetricCG(grid, study.radius).compute(pos, e.by_id("vel"), study.grain_mass,
                                                   (pos[first], end, force))
    sigma = cg.contact_stress + cg.kinetic_stress
    r, z = grid.r, grid.z
    residual = np.gradient(sigma[..., 8], z[1] - z[0], axis=1) + \
        np.gradient(r[:, None] * sigma[..., 6], r[1] - r[0], axis=0) / r[:, None] - cg.density * G
    w = study.radius
    bulk = (r[:, None] > 2 * w) & (r[:, None] < study.silo_radius - 2 * study.diameter) & \
        (z[None, :] > 3 * w) & (z[None, :] < top - 4 * w)
    rho_g = float((cg.density * G)[bulk].mean())
    assert bulk.sum() > 1000
    assert np.sqrt(np.mean(residual[bulk] ** 2)) < 0.05 * rho_g
    assert abs(residual[bulk].mean()) < 0.01 * rho_g
    # compressive and growing with depth
    assert np.all(sigma[..., 8][bulk] < 0)
