"""Hertz-Mindlin contact against theory: restitution, Hertz contact time, Coulomb and no-slip."""
import math

import numpy as np
import pytest

from conftest import RADIUS, engine, floor, material
from silostudy.material import hertz_collision_time


def collide_pair(m, speed, dt_fraction=1 / 200):
    """Two grains head on at relative speed `speed`; returns (restitution, contact time / Hertz)."""
    tc = hertz_collision_time(m, RADIUS, speed)
    dt = tc * dt_fraction
    e = engine([[0, 0, 0], [2 * RADIUS + 1e-12, 0, 0]], m, dt=dt,
               vel=[[speed / 2, 0, 0], [-speed / 2, 0, 0]])
    steps_in_contact = 0
    for _ in range(int(3 / dt_fraction)):
        e.run(1)
        p = e.by_id("pos")
        steps_in_contact += np.linalg.norm(p[1] - p[0]) < 2 * RADIUS
    v = e.by_id("vel")
    return (v[1, 0] - v[0, 0]) / speed, steps_in_contact * dt / tc


def collide_wall(m, speed, dt_fraction=1 / 200):
    tc = hertz_collision_time(m, RADIUS, speed, wall=True)
    dt = tc * dt_fraction
    e = engine([[0, 0, RADIUS + 1e-12]], m, floor(), dt=dt, vel=[[0, 0, -speed]])
    steps_in_contact = 0
    for _ in range(int(3 / dt_fraction)):
        e.run(1)
        steps_in_contact += e.pos[0, 2] < RADIUS
    return e.vel[0, 2] / speed, steps_in_contact * dt / tc


@pytest.mark.parametrize("collide", [collide_pair, collide_wall], ids=["grain", "wall"])
@pytest.mark.parametrize("e", [0.1, 0.5, 0.9, 1.0])
def test_head_on_restitution_within_1_percent(collide, e):
    measured, _ = collide(material(e=e), 1.0)
    assert measured == pytest.approx(e, rel=0.01)


@pytest.mark.parametrize("collide", [collide_pair, collide_wall], ids=["grain", "wall"])
@pytest.mark.parametrize("speed", [0.3, 3.0])
def test_elastic_contact_time_matches_hertz_within_2_percent(collide, speed):
    _, duration = collide(material(e=1.0), speed)
    assert duration == pytest.approx(1.0, rel=0.02)


def test_restitution_is_independent_of_impact_speed():
    m = material(e=0.5)
    slow, _ = collide_pair(m, 0.1)
    fast, _ = collide_pair(m, 5.0)
    assert slow == pytest.approx(fast, rel=0.005)


def resting_height(m, g=9.81):
    """Centre height of a grain resting on the floor: r - static Hertz overlap (m g = k delta^1.5)."""
    mass = 4 / 3 * math.pi * RADIUS ** 3 * 2655.0
    k = 4 / 3 * m.effective_youngs_modulus * math.sqrt(RADIUS)
    return RADIUS - (mass * g / k) ** (2 / 3)


def oblique_impact(mu, vt=1.0, vn=1.0, e=0.9, youngs=5e7):
    """A grain hits the floor obliquely (no spin); returns (J_t, J_n, final vt, final spin)."""
    m = material(e=e, mu=mu, youngs=youngs)
    tc = hertz_collision_time(m, RADIUS, vn, wall=True)
    eng = engine([[0, 0, RADIUS + 1e-12]], m, floor(), dt=tc / 400, vel=[[vt, 0, -vn]])
    mass = eng.mass[0]
    while True:
        eng.run(20)
        if eng.pos[0, 2] > RADIUS * 1.001:
            break
    v = eng.vel[0]
    w = eng.full_step_omega()[0]
    return mass * (v[0] - vt), mass * (v[2] + vn), v[0], w[1]


def test_oblique_impact_small_friction_is_coulomb_within_2_percent():
    mu = 0.05
    jt, jn, _, _ = oblique_impact(mu)
    assert -jt == pytest.approx(mu * jn, rel=0.02)


def test_oblique_impact_large_friction_follows_no_slip_branch():
    """With large mu the contact sticks: the tangential impulse stays far below mu J_n and no
    longer depends on mu (it is set by the tangential spring, not by friction)."""
    jt10, jn10, _, _ = oblique_impact(10.0)
    jt20, _, _, _ = oblique_impact(20.0)
    assert abs(jt10) < 0.1 * 10.0 * jn10
    assert jt10 == pytest.approx(jt20, rel=0.01)
    # and the branches meet: at mu = 0.05 the impulse is Coulomb's, far below the sticking one
    jt_small, _, _, _ = oblique_impact(0.05)
    assert abs(jt_small) < 0.9 * abs(jt10)


def test_sliding_grain_decelerates_at_mu_g_then_rolls_at_five_sevenths():
    mu, v0, g = 0.3, 0.5, 9.81
    m = material(mu=mu)
    dt = 2e-6
    eng = engine([[0, 0, resting_height(m, g)]], m, floor(), dt=dt, gravity=(0, 0, -g),
                 vel=[[v0, 0, 0]])
    eng.run(2000)
    t0, vx0 = eng.time, eng.vel[0, 0]
    eng.run(3000)
    decel = (vx0 - eng.vel[0, 0]) / (eng.time - t0)
    assert decel == pytest.approx(mu * g, rel=0.01)
    # rolling sets in at t = 2 v0 / (7 mu g); run well past it
    eng.run(int(3 * 2 * v0 / (7 * mu * g) / dt))
    assert eng.vel[0, 0] == pytest.approx(5 / 7 * v0, rel=0.01)
    w = eng.full_step_omega()[0]
    assert w[1] * RADIUS == pytest.approx(eng.vel[0, 0], rel=0.01)   # rolls without slip


def test_ball_on_turntable_circles_at_two_sevenths_omega():
    """Released at rest on a bottom turning at Omega, the grain slides, then rolls without slip;
    its centre then moves on a circle at angular frequency 2 Omega / 7."""
    omega_table = 2 * math.pi * 1.0
    m = material(mu=0.5)
    dt = 2e-6
    r0 = 0.02
    eng = engine([[r0, 0, resting_height(m)]], m, floor(omega=omega_table), dt=dt,
                 gravity=(0, 0, -9.81))
    eng.run(int(0.1 / dt))  # slide phase is ~ Omega r0 / (3.5 mu g) < 10 ms; be generous
    samples = []
    for _ in range(60):
        eng.run(int(0.01 / dt))
        samples.append((eng.time, eng.pos[0, 0], eng.pos[0, 1]))
    s = np.array(samples)
    # centre of the circle by least squares, then the angular speed about it
    A = np.c_[2 * s[:, 1], 2 * s[:, 2], np.ones(len(s))]
    cx, cy, _ = np.linalg.lstsq(A, s[:, 1] ** 2 + s[:, 2] ** 2, rcond=None)[0]
    phase = np.unwrap(np.arctan2(s[:, 2] - cy, s[:, 1] - cx))
    rate = np.polyfit(s[:, 0], phase, 1)[0]
    assert rate == pytest.approx(2 * omega_table / 7, rel=0.01)


@pytest.mark.parametrize("youngs, low, high", [(5e7, 0.955, 0.975), (6e9, 0.99, 1.0)],
                         ids=["Y=5e7 Pa", "Y=6e9 Pa (the paper's Y* = 3 GPa)"])
def test_wall_torque_lever_arm_is_the_distance_to_the_wall_surface_point(youngs, low, high):
    """Oblique impact on a plate (1 m/s normal, 1 m/s tangential, mu = 0.5): the torque uses the
    branch to the wall surface point, of length r - overlap, so the spin change falls below the
    rigid-sphere value r J_t / I by about the mean overlap / r: 3.6% at Y = 5e7 Pa, 0.5% at the
    paper's stiffness (README, 'The DEM core'). A lever arm of r would give 1 exactly."""
    jt, _, _, spin = oblique_impact(0.5, youngs=youngs)
    mass = 4 / 3 * math.pi * RADIUS ** 3 * 2655.0
    rigid = -RADIUS * jt / (0.4 * mass * RADIUS ** 2)
    assert low < spin / rigid < high
