"""The batched grain-grain pass (silostudy.dem.pairs): the same forces, torques, springs and
dissipation as a plain row-by-row loop over the list, also for a row longer than a batch, and
its contact-law loop vectorises."""
import math
import re

import numpy as np
import pytest
from numba import njit

from conftest import contact, material

from silostudy.dem import columns, pairs
from silostudy.dem.contact import hertz_mindlin
from silostudy.dem.neighbours import rows_of
from silostudy.dem.jit import FASTMATH
from silostudy.dem.state import V_PRED, W_PRED, Grains, Pairs, Run

RADIUS = 2.9e-3


def scene(rng, n=400, wide_row=0, alike=False):
    """Grains in a box squeezed so that about half of the listed pairs touch, a random list of
    pairs within reach (CSR, j > i), random velocities, spin and springs. With wide_row > 0,
    grain 0 gets that many partners (more than a batch holds); with `alike`, all grains have
    radius RADIUS (otherwise 0.8-1.2 of it)."""
    radius = RADIUS * (np.ones(n) if alike else rng.uniform(0.8, 1.2, n))
    pos = rng.uniform(0.0, 0.03, (n, 3))
    rows = []
    for i in range(n):
        d = np.linalg.norm(pos[i + 1:] - pos[i], axis=1)
        near = np.nonzero(d < 1.1 * (radius[i] + radius[i + 1:]))[0] + i + 1
        rows.append(near)
    if wide_row:
        # grain 0 sits among many others: put them on a shell around it, half within reach
        others = np.arange(1, wide_row + 1)
        u = rng.normal(size=(wide_row, 3))
        u /= np.linalg.norm(u, axis=1)[:, None]
        reach = radius[0] + radius[others]
        pos[others] = pos[0] + u * (reach * rng.uniform(0.95, 1.05, wide_row))[:, None]
        rows[0] = others
    row_start = np.zeros(n + 1, dtype=np.int64)
    row_start[1:] = np.cumsum([len(r) for r in rows])
    partner = np.concatenate(rows).astype(np.int64)
    mass = 2655.0 * 4.0 / 3.0 * math.pi * radius ** 3
    vel, omega = rng.normal(scale=0.2, size=(n, 3)), rng.normal(scale=20.0, size=(n, 3))
    pred = np.hstack([rng.normal(scale=0.2, size=(n, 3)), rng.normal(scale=20.0, size=(n, 3))])
    g = Grains(pos, vel, omega, pred, np.zeros((n, 3)), np.zeros((n, 3)), radius, mass, 1.0 / mass,
               1.0 / (0.4 * mass * radius ** 2), np.zeros(n), np.zeros((0, 4)),
               np.zeros((n, 0, 3)), np.zeros((0, 0, 3)), np.zeros(n, dtype=np.int64))
    xi = rng.normal(scale=1e-6, size=(len(partner), 3))
    p = Pairs(row_start, partner, xi, np.zeros((len(partner), 3)), np.zeros(len(partner)),
              row_start, np.arange(len(partner), dtype=np.uint32),
              rows_of(row_start).astype(np.uint32), partner.astype(np.uint32), row_start.copy(),
              np.zeros(len(partner), dtype=np.uint8))
    return g, p


def row_by_row(g, p, c, run):
    """The reference: each listed pair in turn, the law on the pairs that touch."""
    acc = np.zeros((len(g.radius), 6))
    xi = p.xi.copy()
    force = np.zeros_like(p.force)
    half = np.full(len(p.partner), -1.0)
    dissipated = np.zeros(len(g.radius))
    law = hertz_mindlin.py_func
    for i in range(len(g.radius)):
        for k in range(p.row_start[i], p.row_start[i + 1]):
            j = p.partner[k]
            d = g.pos[i] - g.pos[j]
            dist = np.linalg.norm(d)
            overlap = g.radius[i] + g.radius[j] - dist
            if overlap <= 0.0:
                xi[k] = 0.0
                continue
            n = d / dist
            ai, aj = g.radius[i] - overlap / 2, g.radius[j] - overlap / 2
            vp, wp = g.pred[:, V_PRED:V_PRED + 3], g.pred[:, W_PRED:W_PRED + 3]
            v = vp[i] - vp[j] - np.cross(ai * wp[i] + aj * wp[j], n)
            r_eff = g.radius[i] * g.radius[j] / (g.radius[i] + g.radius[j])
            m_eff = g.mass[i] * g.mass[j] / (g.mass[i] + g.mass[j])
            fx, fy, fz, hx, hy, hz, e = law(c, *n, overlap, r_eff, m_eff, *v, *xi[k], run.dt, True)
            f = np.array([fx, fy, fz])
            xi[k] = hx, hy, hz
            q = -np.cross(n, f)
            acc[i, :3] += f
            acc[i, 3:] += ai * q
            acc[j, :3] -= f
            acc[j, 3:] += aj * q
            force[k] = f
            half[k] = overlap / 2
            dissipated[i] += e
    return acc, xi, force, half, dissipated


@pytest.mark.parametrize("wide_row, alike", [(0, False), (pairs.BATCH + 50, False), (0, True)])
def test_batched_pass_matches_a_row_by_row_loop(rng, wide_row, alike):
    """The batched pass against a row-by-row loop with the scalar law; for alike grains with
    the reduced radius and mass as Run's constants (the reference computes them per pair)."""
    g, p = scene(rng, wide_row=wide_row, alike=alike)
    c = contact(material(e=0.5, mu=0.3))
    r0, m0 = (RADIUS, g.mass[0]) if alike else (0.0, 0.0)
    run = Run(1e-5, 0.0, 0.0, -9.81, 1.0, 1.0, 1.0, r0 * r0 / (r0 + r0) if alike else 0.0,
              m0 * m0 / (m0 + m0) if alike else 0.0, True, True)
    touching = row_by_row(g, p, c, run)[3] > 0
    assert 0.2 < touching.mean() < 0.8               # both kinds of pair are there
    if wide_row:
        assert p.row_start[1] > pairs.BATCH
    ref_acc, ref_xi, ref_force, ref_half, ref_diss = row_by_row(g, p, c, run)
    acc = np.zeros_like(ref_acc)
    pairs.pair_block(0, len(g.radius), g, p, c, run, acc)
    scale = np.abs(ref_acc).max(axis=0)
    # the same sums in the same order (numpy's cross product and norm round differently)
    assert np.abs(acc - ref_acc).max(axis=0) == pytest.approx(0.0, abs=1e-12 * scale.max())
    np.testing.assert_allclose(p.xi, ref_xi, rtol=1e-12, atol=1e-12 * np.abs(ref_xi).max())
    np.testing.assert_allclose(p.force, ref_force, rtol=1e-12, atol=1e-12 * np.abs(ref_force).max())
    np.testing.assert_allclose(p.half, ref_half, rtol=1e-12)
    np.testing.assert_allclose(g.dissipated, ref_diss, rtol=1e-9, atol=1e-9 * np.abs(ref_diss).max())
    assert np.all(p.xi[~touching] == 0.0)            # the springs of parted pairs reset


def test_contact_output_and_energy_books_leave_the_forces_unchanged_bit_for_bit(rng):
    g, p = scene(rng)
    c = contact(material(e=0.5, mu=0.3))
    xi0 = p.xi.copy()
    results = []
    for flags in ((True, True), (False, False)):
        run = Run(1e-5, 0.0, 0.0, -9.81, 1.0, 1.0, 1.0, 0.0, 0.0, *flags)
        p.xi[:] = xi0
        acc = np.zeros((len(g.radius), 6))
        pairs.pair_block(0, len(g.radius), g, p, c, run, acc)
        results.append((acc, p.xi.copy()))
    np.testing.assert_array_equal(results[0][0], results[1][0])
    np.testing.assert_array_equal(results[0][1], results[1][1])


def test_the_contact_law_loop_vectorises():
    """The point of the columns: LLVM turns the law's loops (alike grains, with the reduced
    radius and mass as constants, and unlike ones or walls, with them in columns) into vector code:
    two vector bodies over doubles in the IR. A contact parameter or a branch added to the law
    that breaks this would cost ~6 ns a contact or more (pairs.py's docstring)."""
    law = njit(fastmath=FASTMATH, error_model="numpy")(columns.contact_law.py_func)
    c = contact(material())
    law(4, c, 1e-3, 1e-4, 1e-5, False, np.ones((columns.COLUMNS, columns.BATCH)))
    ir = law.inspect_llvm(law.signatures[0])
    bodies = re.findall(r"^vector\.body[0-9]*:", ir, flags=re.M)
    assert len(bodies) == 2 and "x double>" in ir, bodies


@njit(fastmath=FASTMATH, error_model="numpy")
def _one_contact(c, x, r_eff, m_eff, dt, track):
    """The compiled scalar law for one contact of inputs x (the columns NX..XI_Z but R_EFF,
    M_EFF), called once a contact: no loop to vectorise."""
    return hertz_mindlin(c, x[0], x[1], x[2], x[3], r_eff, m_eff, x[4], x[5], x[6], x[7], x[8],
                         x[9], dt, track)


@pytest.mark.parametrize("alike", [True, False])
@pytest.mark.parametrize("track", [True, False])
def test_the_vectorised_law_gives_the_scalar_laws_bits(rng, alike, track):
    """contact_law's vector loop (branches made selects) against the compiled scalar law, one
    contact at a time, bit for bit: springs that turned little (the series of the rescale) or
    much (its square root), new ones (zero), contacts that stick and slide; the reduced radius
    and mass as constants (alike grains) or columns."""
    from silostudy.dem.columns import (DISSIPATED, FX, FY, FZ, M_EFF, NEW_XI_X, NEW_XI_Y,
                                       NEW_XI_Z, NX, NY, NZ, OVERLAP, R_EFF, VX, VY, VZ, XI_X,
                                       XI_Y, XI_Z)
    m = columns.BATCH - 3                       # (a vector remainder too)
    cols = np.zeros((columns.COLUMNS, columns.BATCH))
    n = rng.normal(size=(m, 3))
    n /= np.linalg.norm(n, axis=1)[:, None]
    xi = rng.normal(scale=1e-6, size=(m, 3))
    kind = rng.integers(0, 3, m)        # 0: nearly in the tangent plane, 1: anywhere, 2: zero
    xi_t = xi - (xi * n).sum(axis=1)[:, None] * n
    tilt = rng.uniform(0.0, 5e-3, m) * np.linalg.norm(xi_t, axis=1)   # ratio < 2.5e-5
    xi = np.where((kind == 0)[:, None], xi_t + tilt[:, None] * n, xi)
    xi[kind == 2] = 0.0
    cols[[NX, NY, NZ], :m] = n.T
    cols[OVERLAP, :m] = rng.uniform(1e-7, 5e-5, m)
    cols[R_EFF, :m] = 2e-3 if alike else rng.uniform(1e-3, 3e-3, m)
    cols[M_EFF, :m] = 3e-4 if alike else rng.uniform(1e-4, 5e-4, m)
    cols[[VX, VY, VZ], :m] = rng.normal(scale=0.2, size=(3, m))
    cols[[XI_X, XI_Y, XI_Z], :m] = xi.T
    c = contact(material(e=0.5, mu=0.3))
    dt = 1e-5
    columns.contact_law(m, c, 2e-3 if alike else 0.0, 3e-4 if alike else 0.0, dt, track, cols)
    inputs = [NX, NY, NZ, OVERLAP, VX, VY, VZ, XI_X, XI_Y, XI_Z]
    reference = np.array([_one_contact(c, np.ascontiguousarray(cols[inputs, q]), cols[R_EFF, q],
                                       cols[M_EFF, q], dt, track) for q in range(m)]).T
    outputs = cols[[FX, FY, FZ, NEW_XI_X, NEW_XI_Y, NEW_XI_Z, DISSIPATED], :m]
    np.testing.assert_array_equal(outputs, reference)
    # every case is there: sliding (the spring truncated to the Coulomb force) and sticking
    f_t = reference[:3] - (reference[:3] * n.T).sum(axis=0) * n.T
    k_t = c.kt * np.sqrt(cols[R_EFF, :m] * cols[OVERLAP, :m])
    slid = np.isclose(np.linalg.norm(reference[3:6], axis=0) * k_t, np.linalg.norm(f_t, axis=0),
                      rtol=1e-9)
    assert 0 < slid.sum() < m and np.all(np.bincount(kind, minlength=3) > 0)


def test_split_keeps_the_near_pairs_in_list_order_and_clears_the_others(rng):
    """pairs.split_near on a squeezed scene: the near pairs are those with gap < the shell, in
    list order, with their rows and partners; every other pair's spring is zeroed and its
    overlap marked apart, the near ones' kept, in 1 to 16 blocks of rows alike (the split runs
    parallel over the force pass's blocks); the force pass over the near pairs then gives
    what a row-by-row loop over the whole list gives. It also says whether the list is
    outdated now and whether the drift must check it before the next split (cases worked by
    hand from neighbours.list_outdated: two grains' displacements since the build apart by the
    skin, or one grain's by its room to the walls; half the shell more before the next split)."""
    from silostudy.dem.state import Work
    from silostudy.dem.stepper import accumulator_rows
    g, p = scene(rng)
    c = contact(material(e=0.5, mu=0.3))
    shell, half_skin = 0.05 * RADIUS, 0.1 * RADIUS
    run = Run(1e-5, 0.0, 0.0, -9.81, half_skin ** 2, shell, (0.5 * shell) ** 2, 0.0, 0.0,
              True, True)
    p.half[:] = 0.25
    xi0, half0 = p.xi.copy(), p.half.copy()
    rows = rows_of(p.row_start)
    gap = (np.linalg.norm(g.pos[rows] - g.pos[p.partner], axis=1)
           - g.radius[rows] - g.radius[p.partner])
    near = gap < shell
    assert 0.3 < near.mean() < 0.9 and (gap[near] > 0).any()      # near pairs apart, too
    n = len(g.radius)
    h = half_skin      # the shell is h / 2: a grain may move h / 4 before the next split
    one, two, alike = np.zeros((n, 3)), np.zeros((n, 3)), np.full((n, 3), 3.0 * h)
    one[7, 2] = 1.0
    two[7, 2], two[9, 2] = 1.0, -1.0
    cases = (   # displacements since the build, grain 7's room to the walls, (now, soon)
        (0.0 * one, np.inf, 0, 0),
        (0.7 * h * one, np.inf, 0, 0),
        (0.5 * h * one, np.inf, 0, 0),
        (1.1 * h * one, np.inf, 0, 1),        # beyond half the skin, but from grains at rest
        (1.9 * h * one, np.inf, 0, 1),
        (1.1 * h * two, np.inf, 1, 1),        # two grains moved apart by 1.1 skins
        (0.9 * h * two, np.inf, 0, 1),
        (0.6 * h * two, np.inf, 0, 0),
        (alike, np.inf, 0, 0),                # the whole bed moved 2.6 skins alike
        (0.5 * h * one, 0.4 * h, 1, 1),       # a wall within grain 7's reach
        (0.5 * h * one, 0.7 * h, 0, 1),       # and within it with a quarter h more
        (0.5 * h * one, 0.8 * h, 0, 0))
    for case, (moved, room, outdated, check) in enumerate(cases):
        p.xi[:], p.half[:] = xi0, half0
        for a in (p.near, p.near_row, p.near_partner, p.near_start):
            a[:] = 12345                      # (what a block fails to write shows)
        pos_build = g.pos - moved
        wall_room = np.full(n, np.inf)
        wall_room[7] = room
        # the split's blocks are the force pass's (one a thread): the same arrays for any count
        blocks = (1, 2, 3, 7, 16)[case % 5]
        work = Work(np.zeros((0, 6)), accumulator_rows(p.row_start, p.row_start, p.partner, blocks),
                    np.zeros((n, 8)), pos_build, np.zeros((n, 3)),
                    np.full(1, 7, dtype=np.int64), wall_room)
        assert pairs.split_near(g, p, run, work) == outdated, (moved.max(), room)
        assert work.check_build[0] == check, (moved.max(), room)
        m = p.near_start[-1]
        np.testing.assert_array_equal(p.near[:m], np.nonzero(near)[0])
        np.testing.assert_array_equal(p.near_row[:m], rows[near])
        np.testing.assert_array_equal(p.near_partner[:m], p.partner[near])
        np.testing.assert_array_equal(np.diff(p.near_start), np.bincount(rows[near], minlength=n))
        np.testing.assert_array_equal(p.xi[near], xi0[near])
        assert np.all(p.xi[~near] == 0.0) and np.all(p.half[~near] == -1.0)
        np.testing.assert_array_equal(p.half[near], half0[near])
        np.testing.assert_array_equal(work.pos_split, g.pos)
    p.xi[:] = xi0
    ref_acc, ref_xi = row_by_row(g, p, c, run)[:2]
    p.xi[:] = xi0
    pairs.split_near(g, p, run, work)
    acc = np.zeros_like(ref_acc)
    pairs.pair_block(0, n, g, p, c, run, acc)
    assert np.abs(acc - ref_acc).max() <= 1e-12 * np.abs(ref_acc).max()
    np.testing.assert_allclose(p.xi, ref_xi, rtol=1e-12, atol=1e-12 * np.abs(ref_xi).max())


def test_the_fastest_approach_is_the_largest_over_the_lists_pairs_for_any_thread_count(rng):
    # 3000 grains: the scan goes in chunks of rows (jit.scan_chunks); a fast pair planted in each
    # row in turn shows a chunk that stops short
    import numba

    from silostudy.dem.neighbours import build_pairs, cell_sort
    from silostudy.dem.pairs import pair_max_approach
    n, radius = 3000, np.full(3000, 1.5e-3)
    pos = rng.uniform(0.0, 0.06, size=(n, 3))
    order, cell_of, cell_start, _, dims = cell_sort(pos, 2 * radius.max() + 5e-4)
    pos = pos[order]
    row_start, partner = build_pairs(pos, radius, 5e-4, cell_of, cell_start, dims)
    vel = rng.normal(scale=0.1, size=(n, 3))
    rows = np.repeat(np.arange(n), np.diff(row_start))
    d = pos[rows] - pos[partner]
    vn = np.einsum("ij,ij->i", vel[rows] - vel[partner], d) / np.linalg.norm(d, axis=1)
    before = numba.get_num_threads()
    try:
        def found(v):
            answers = []
            for threads in (1, 2):
                numba.set_num_threads(threads)
                answers.append(pair_max_approach(pos, v, radius, row_start, partner))
            assert answers[0] == answers[1]
            return answers[0]
        assert found(vel) == pytest.approx(max(0.0, float(np.max(-vn))), rel=1e-12)
        for i in np.unique(rows):
            planted = vel.copy()
            j = partner[row_start[i]]
            planted[i] = 5.0 * (pos[j] - pos[i]) / np.linalg.norm(pos[j] - pos[i])
            assert found(planted) > 4.5, i
    finally:
        numba.set_num_threads(before)
