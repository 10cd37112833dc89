"""Wall kinds (silostudy.dem.wallkinds): closest points against brute-force geometry, the schema
and the export surfaces from the table, and a test-only kind added by one table entry."""
import math
import subprocess
import sys
import textwrap

import numpy as np
import pytest

from silostudy.dem.contact import hertz_mindlin
from silostudy.dem.state import V_PRED, W_PRED
from silostudy.dem.wallkinds import KINDS, kind_named, walls_schema
from silostudy.dem.walls import WallSet, surface_velocity, wall_closest
from silostudy.scene import scene_from_dict
from silostudy.validate import ConfigError

WALLS = {"plane": ((0.01, -0.02, 0.03), (0.2, 0.3, 0.93), (0.012, 0.05)),
         "cylinder": ((0.0, 0.01, 0.0), (0.1, 0.0, 1.0), (0.04,))}


def brute_closest(kind, point, axis, params, x):
    """The nearest of many points sampled on the wall's surface."""
    pts, _ = kind.surface(point, axis, params, (0.2, 0.0, 0.0), n=720)
    if kind.name == "cylinder":        # a dense stack of rings instead of two
        a = np.asarray(axis) / np.linalg.norm(axis)
        h = np.linspace(-0.1, 0.1, 801)
        ring = pts[:720] - np.asarray(point)
        pts = (np.asarray(point) + h[:, None, None] * a + ring[None]).reshape(-1, 3)
    else:                              # fill the annulus with rings
        u = pts[:720] - np.asarray(point)
        u /= np.linalg.norm(u, axis=1)[:, None]
        rr = np.linspace(params[0], params[1], 400)
        pts = (np.asarray(point) + rr[:, None, None] * u[None]).reshape(-1, 3)
    d = np.linalg.norm(pts - x, axis=1)
    return pts[np.argmin(d)], d.min()


@pytest.mark.parametrize("name", list(WALLS))
def test_closest_point_agrees_with_brute_force_geometry(name, rng):
    code, kind = kind_named(name)
    point, axis, params = WALLS[name]
    walls = WallSet()
    walls.add(name, point, axis, params)
    w = walls.arrays()
    for x in rng.uniform(-0.03, 0.06, size=(25, 3)):
        cx, cy, cz, valid = wall_closest(w, 0, *x)
        _, d_brute = brute_closest(kind, point, np.asarray(axis) / np.linalg.norm(axis), params, x)
        assert valid
        assert np.linalg.norm(np.array([cx, cy, cz]) - x) == pytest.approx(d_brute, abs=2e-4)


def test_the_schema_lists_every_kind_and_a_scene_of_each_validates():
    item = walls_schema()
    assert item["properties"]["type"]["enum"] == [k.name for k in KINDS]
    doc = {"material": {"youngs_modulus": 5e7, "poisson_ratio": 0.3, "restitution": 0.9,
                        "friction": 0.5, "density": 2655.0},
           "time_step": 1e-6, "duration": 0.001,
           "grains": {"radius": 0.0029, "positions": [[0, 0, 0.01]]},
           "walls": [{"type": "plane", "point": [0, 0, 0], "normal": [0, 0, 1],
                      "inner_radius": 0.005},
                     {"type": "cylinder", "point": [0, 0, 0], "radius": 0.03}]}
    scene = scene_from_dict(doc)
    assert len(scene.walls) == 2 and scene.walls.kind(1).name == "cylinder"
    assert scene.walls.to_docs()[0]["inner_radius"] == 0.005
    doc["walls"].append({"type": "cone", "point": [0, 0, 0]})
    with pytest.raises(ConfigError, match=r"^key 'walls.2.type'"):
        scene_from_dict(doc)


@pytest.mark.parametrize("name", list(WALLS))
def test_export_surface_lies_on_the_wall(name):
    code, kind = kind_named(name)
    point, axis, params = WALLS[name]
    a = np.asarray(axis) / np.linalg.norm(axis)
    pts, tri = kind.surface(point, a, params, (0.1, 0.0, 0.1))
    walls = WallSet()
    walls.add(name, point, axis, params)
    w = walls.arrays()
    for p in pts:
        cx, cy, cz, _ = wall_closest(w, 0, *p)
        assert np.linalg.norm(np.array([cx, cy, cz]) - p) < 1e-12
    assert tri.max() < len(pts) and tri.shape[1] == 3


BALL_KIND = '''
import math
import numpy as np
from silostudy.dem.jit import kernel
from silostudy.dem.wallkinds import WallKind, register

@kernel(inline="always")
def ball_closest(px, py, pz, ax, ay, az, radius, _u1, _u2, x, y, z):
    """The outside of a ball of `radius` about p."""
    dx, dy, dz = x - px, y - py, z - pz
    d = math.sqrt(dx * dx + dy * dy + dz * dz)
    if d == 0.0:
        return 0.0, 0.0, 0.0, False
    s = radius / d
    return px + s * dx, py + s * dy, pz + s * dz, True

def ball_surface(point, axis, params, extent, n=24):
    t, p = np.meshgrid(np.linspace(0, np.pi, n), np.linspace(0, 2 * np.pi, n, endpoint=False))
    pts = np.asarray(point) + params[0] * np.c_[(np.sin(t) * np.cos(p)).ravel(),
                                                (np.sin(t) * np.sin(p)).ravel(), np.cos(t).ravel()]
    return pts, np.zeros((0, 3), dtype=int)

BALL = register(WallKind(
    name="ball", axis_key="axis", axis_required=False, params=("radius",), defaults={},
    closest=ball_closest, schema={"radius": {"type": "number", "exclusiveMinimum": 0}},
    surface=ball_surface, trace=lambda *a: [], reach=lambda params: params[0]))
'''


@pytest.mark.slow
def test_a_test_only_kind_is_one_table_entry(tmp_path):
    """A ball obstacle, registered from outside the package: the scene schema accepts it, the
    engine dispatches to it, and a grain dropped on its top rebounds at the restitution."""
    (tmp_path / "ballkind.py").write_text(BALL_KIND)
    script = textwrap.dedent("""
        import math, sys
        import ballkind                      # registers the kind before the engine is imported
        from silostudy.scene import scene_from_dict
        from silostudy.material import hertz_collision_time
        doc = {"material": {"youngs_modulus": 5e7, "poisson_ratio": 0.3, "restitution": 0.9,
                            "friction": 0.5, "density": 2655.0},
               "gravity": [0, 0, 0], "time_step": 2e-6, "duration": 0.002,
               "grains": {"radius": 0.0029, "positions": [[0, 0, 0.02 + 0.0029 + 1e-9]],
                          "velocities": [[0, 0, -0.5]]},
               "walls": [{"type": "ball", "point": [0, 0, 0], "radius": 0.02}]}
        scene = scene_from_dict(doc)
        e = scene.engine()
        e.run(1000)
        print(e.vel[0, 2] / 0.5, e.vel[0, 0], e.pos[0, 2])
    """)
    res = subprocess.run([sys.executable, "-c", script], cwd=tmp_path, capture_output=True,
                         text=True, timeout=600, env={"PYTHONPATH": str(tmp_path), "PATH": "/usr/bin"})
    assert res.returncode == 0, res.stderr[-2000:]
    e, vx, z = (float(v) for v in res.stdout.split())
    assert e == pytest.approx(0.9, rel=0.01)
    assert abs(vx) < 1e-9 and z > 0.0229


def scalar_wall_forces(g, walls, c, dt, track, wall_xi, wall_force, out):
    """The reference: each grain's walls one contact at a time with the law inlined (the pass
    the batched one replaced), summed per grain in wall order into out[i] (W_* columns)."""
    for i in range(g.pos.shape[0]):
        x, y, z = g.pos[i, 0], g.pos[i, 1], g.pos[i, 2]
        r = g.radius[i]
        s = np.zeros(7)
        for w in range(walls.kind.shape[0]):
            if (g.wall_near[i] >> w) & 1 == 0:
                continue
            cx, cy, cz, valid = wall_closest(walls, w, x, y, z)
            ddx, ddy, ddz = x - cx, y - cy, z - cz
            dist2 = ddx * ddx + ddy * ddy + ddz * ddz
            if not valid or dist2 >= r * r or dist2 == 0.0:
                wall_xi[i, w] = 0.0
                wall_force[i, w] = 0.0
                continue
            dist = math.sqrt(dist2)
            nx, ny, nz = ddx / dist, ddy / dist, ddz / dist
            arm = r if c.wall_arm_radius > 0.0 else dist
            bx, by, bz = -arm * nx, -arm * ny, -arm * nz
            v, spin = g.pred[i, V_PRED:V_PRED + 3], g.pred[i, W_PRED:W_PRED + 3]
            vx = v[0] + spin[1] * bz - spin[2] * by
            vy = v[1] + spin[2] * bx - spin[0] * bz
            vz = v[2] + spin[0] * by - spin[1] * bx
            if walls.omega[w] != 0.0:
                ux, uy, uz = surface_velocity(walls, w, cx, cy, cz)
                vx -= ux
                vy -= uy
                vz -= uz
            gx, gy, gz, xix, xiy, xiz, d = hertz_mindlin(
                c, nx, ny, nz, r - dist, r, g.mass[i], vx, vy, vz, wall_xi[i, w, 0],
                wall_xi[i, w, 1], wall_xi[i, w, 2], dt, track)
            wall_xi[i, w, 0], wall_xi[i, w, 1], wall_xi[i, w, 2] = xix, xiy, xiz
            wall_force[i, w, 0], wall_force[i, w, 1], wall_force[i, w, 2] = gx, gy, gz
            s[0] += gx
            s[1] += gy
            s[2] += gz
            s[3] += by * gz - bz * gy
            s[4] += bz * gx - bx * gz
            s[5] += bx * gy - by * gx
            s[6] += d
        out[i] = s


@pytest.mark.parametrize("arm_radius", [False, True])
def test_the_batched_wall_pass_is_the_contact_by_contact_loop_bit_for_bit(rng, arm_radius):
    """silostudy.dem.walls.wall_block (contacts gathered into columns, the vectorised law, the
    sums per grain in wall order) against the loop over each grain's walls with the scalar law:
    more contacts than a batch holds (the batch is flushed mid-grain), unlike grains, a turning
    plate with a hole and a cylinder, springs that stick and slide, grains near a wall they do
    not touch (their springs cleared). Equal bit for bit."""
    from numba import njit

    from conftest import contact, material
    from silostudy.dem.columns import BATCH
    from silostudy.dem.jit import FASTMATH
    from silostudy.dem.state import Grains, Run
    from silostudy.dem.walls import WALL_SUMS, wall_block, with_candidates

    n = 4 * BATCH
    rc, r_hole = 0.05, 0.01
    w = WallSet()
    w.add_plate((0, 0, 0), (0, 0, 1), r_in=r_hole, omega=6.0)
    w.add_cylinder((0, 0, 0), (0, 0, 1), rc)
    walls = w.arrays()
    radius = rng.uniform(2.5e-3, 3.2e-3, n)
    phi = rng.uniform(0, 2 * math.pi, n)
    rho = np.where(rng.random(n) < 0.5, rc - radius * rng.uniform(0.9, 1.1, n),
                   rng.uniform(0, rc - 4e-3, n))        # half against the cylinder
    z = np.where(rng.random(n) < 0.6, radius * rng.uniform(0.95, 1.05, n),
                 rng.uniform(0.01, 0.05, n))            # most on the plate (some over the hole)
    pos = np.column_stack([rho * np.cos(phi), rho * np.sin(phi), z])
    mass = 2655.0 * 4.0 / 3.0 * math.pi * radius ** 3
    xi = rng.normal(scale=2e-6, size=(n, 2, 3))
    pred = np.hstack([rng.normal(scale=0.2, size=(n, 3)), rng.normal(scale=20.0, size=(n, 3))])
    g = Grains(pos, np.zeros((n, 3)), np.zeros((n, 3)), pred, np.zeros((n, 3)), np.zeros((n, 3)),
               radius, mass, 1 / mass, 1 / mass, np.zeros(n), np.zeros((0, 4)), xi.copy(),
               np.full((n, 2, 3), 7.0), np.full(n, 3, dtype=np.int64))
    walls = with_candidates(walls, g.wall_near)      # (every grain near both walls)
    c = contact(material(e=0.5, mu=0.3, youngs=5e7, wall_lever="radius" if arm_radius
                         else "surface"))
    run = Run(1e-5, 0.0, 0.0, -9.81, 1.0, 1.0, 1.0, 0.0, 0.0, True, True)
    batched = np.zeros((n, WALL_SUMS))
    wall_block(0, n, g, walls, c, run, batched)

    reference = np.zeros((n, WALL_SUMS))
    ref_xi, ref_force = xi.copy(), np.full((n, 2, 3), 7.0)
    njit(fastmath=FASTMATH, error_model="numpy")(scalar_wall_forces)(
        g, walls, c, run.dt, True, ref_xi, ref_force, reference)
    touching = np.abs(ref_force).sum(axis=2) != 0                    # (grain, wall) contacts
    assert np.count_nonzero(touching) > 1.5 * BATCH                   # a batch flushed
    assert np.count_nonzero(~touching) > 0                            # cleared by a release
    np.testing.assert_array_equal(batched, reference)
    np.testing.assert_array_equal(g.wall_xi, ref_xi)
    np.testing.assert_array_equal(g.wall_force, ref_force)
    # in blocks of rows (as threads run it): each block visits its own grains' candidates
    g.wall_xi[:] = xi
    g.wall_force[:] = 7.0
    blocks = np.zeros((n, WALL_SUMS))
    for lo, hi in ((0, 1), (1, n // 3), (n // 3, n // 3), (n // 3, n)):
        wall_block(lo, hi, g, walls, c, run, blocks)
    np.testing.assert_array_equal(blocks, reference)
    np.testing.assert_array_equal(g.wall_xi, ref_xi)


def test_the_fastest_approach_to_a_wall_counts_the_grains_near_it_for_any_thread_count(rng):
    # 2000 grains over a floor at z = 0 turning at 3 rad/s: the scan goes in chunks of grains
    # (jit.scan_chunks); the fastest approach is the largest downward speed relative to the
    # floor's surface of the grains marked near it; one planted in each grain in turn shows a
    # chunk that stops short
    import numba

    from silostudy.dem.walls import wall_max_approach
    n = 2000
    w = WallSet()
    w.add_plate([0.0, 0.0, 0.0], [0.0, 0.0, 1.0], omega=3.0)
    walls = w.arrays()
    pos = rng.uniform([-0.05, -0.05, 0.001], [0.05, 0.05, 0.02], size=(n, 3))
    vel = rng.normal(scale=0.1, size=(n, 3))
    near = (rng.random(n) < 0.5).astype(np.int64)
    surface = 3.0 * np.stack([-pos[:, 1], pos[:, 0], np.zeros(n)], axis=1)   # w x r about z
    down = -(vel - surface)[:, 2]
    before = numba.get_num_threads()
    try:
        def found(v, marks):
            answers = []
            for threads in (1, 2):
                numba.set_num_threads(threads)
                answers.append(wall_max_approach(pos, v, walls, marks))
            assert answers[0] == answers[1]
            return answers[0]
        assert found(vel, near) == pytest.approx(max(0.0, float(down[near == 1].max())),
                                                 rel=1e-12)
        for i in range(n):
            planted, marks = vel.copy(), near.copy()
            planted[i] = [0.0, 0.0, -4.0]
            marks[i] = 1
            assert found(planted, marks) > 3.5, i
    finally:
        numba.set_num_threads(before)
