"""Axisymmetric coarse-grained fields against exact properties (mass, packing, rigid motions,
static momentum balance)."""
import math

import numpy as np
import pytest

from silostudy.cg.axisymmetric import AxisymmetricCG, Grid

R = 2.9e-3
RHO_P = 2655.0
M = RHO_P * 4 / 3 * math.pi * R ** 3


def random_cylinder(n, radius, height, rng, z0=0.0):
    r = radius * np.sqrt(rng.uniform(0, 1, n))
    t = rng.uniform(0, 2 * np.pi, n)
    return np.c_[r * np.cos(t), r * np.sin(t), z0 + rng.uniform(0, height, n)]


def ring_integral(grid, field):
    dr = grid.r[1] - grid.r[0]
    dz = grid.z[1] - grid.z[0]
    return float(np.sum(field * 2 * np.pi * grid.r[:, None]) * dr * dz)


@pytest.mark.parametrize("width", [0.5 * R, R, 2 * R])
def test_density_integrates_to_total_mass(width):
    rng = np.random.default_rng(1)
    pos = random_cylinder(400, 0.03, 0.04, rng, z0=0.02)
    grid = Grid.uniform(0.03 + 4 * width + 0.002, 0.0, 0.08, 120, 161)
    cg = AxisymmetricCG(grid, width).compute(pos, np.zeros_like(pos), M)
    assert ring_integral(grid, cg.density) == pytest.approx(400 * M, rel=1e-3)


def test_uniform_packing_gives_the_mean_volume_fraction():
    rng = np.random.default_rng(2)
    radius, height, n = 0.04, 0.06, 6000
    pos = random_cylinder(n, radius, height, rng)
    grid = Grid.uniform(radius, 0.0, height, 40, 61)
    cg = AxisymmetricCG(grid, R).compute(pos, np.zeros_like(pos), M)
    bulk = (grid.r[:, None] < radius - 3 * R) & (grid.z[None, :] > 3 * R) & \
           (grid.z[None, :] < height - 3 * R)
    weights = np.broadcast_to(grid.r[:, None], bulk.shape)[bulk]
    mean_phi = np.average(cg.volume_fraction[bulk], weights=weights)
    expected = n * 4 / 3 * math.pi * R ** 3 / (math.pi * radius ** 2 * height)
    assert mean_phi == pytest.approx(expected, rel=0.02)


def test_axial_translation_gives_that_velocity_and_no_kinetic_stress():
    rng = np.random.default_rng(3)
    pos = random_cylinder(2000, 0.03, 0.05, rng)
    vel = np.tile([0.0, 0.0, -0.7], (len(pos), 1))
    grid = Grid.uniform(0.03, 0.0, 0.05, 30, 40)
    cg = AxisymmetricCG(grid, R).compute(pos, vel, M)
    has = cg.density > 1e-3 * cg.density.max()
    assert np.allclose(cg.velocity[has][:, 2], -0.7, rtol=1e-12)
    assert np.allclose(cg.velocity[has][:, :2], 0.0, atol=1e-12)
    scale = np.max(cg.density) * 0.7 ** 2
    assert np.max(np.abs(cg.kinetic_stress)) < 1e-12 * scale


def test_rigid_rotation_gives_omega_r_and_small_kinetic_stress():
    rng = np.random.default_rng(4)
    radius, height = 0.05, 0.05
    # dense random positions (overlaps do not matter here): the kernel-weighted mean radius of the
    # grains near a ring is r to within its sampling noise, ~ w / sqrt(grains in the kernel)
    pos = random_cylinder(30000, radius, height, rng)
    omega = 3.0
    vel = omega * np.c_[-pos[:, 1], pos[:, 0], np.zeros(len(pos))]
    grid = Grid.uniform(radius, 0.0, height, 25, 21)
    cg = AxisymmetricCG(grid, R).compute(pos, vel, M)
    bulk = (grid.r[:, None] > 5 * R) & (grid.r[:, None] < radius - 3 * R) & \
           (grid.z[None, :] > 3 * R) & (grid.z[None, :] < height - 3 * R)
    v_theta = cg.velocity[..., 1]
    r = np.broadcast_to(grid.r[:, None], v_theta.shape)
    assert np.allclose(v_theta[bulk], omega * r[bulk], rtol=0.01)
    bound = cg.density * (omega * cg.cutoff) ** 2
    assert np.all(np.abs(cg.kinetic_stress[bulk]).max(axis=-1) < bound[bulk])


def test_results_read_before_the_call_that_makes_them_name_that_call():
    from silostudy.cg.axisymmetric import TimeAverage
    cg = AxisymmetricCG(Grid.uniform(0.03, 0.0, 0.05, 5, 5), R)
    with pytest.raises(RuntimeError, match=r"density is read before compute\(pos, vel, mass\)"):
        cg.density
    avg = TimeAverage(cg)
    with pytest.raises(RuntimeError, match=r"add\(pos, vel, mass\) for each frame, then conclude"):
        avg.mean
    pos = np.array([[0.01, 0.0, 0.02]])
    avg.add(pos, np.zeros_like(pos), M)
    with pytest.raises(RuntimeError, match=r"before conclude\(\) was called"):
        avg.mean
    avg.conclude()
    assert avg.mean["density"].sum() > 0
    with pytest.raises(RuntimeError, match="contact_stress"):
        cg.contact_stress
