"""Wall kinds (silostudy.dem.wallkinds): closest points against brute-force geometry, the schema
and the export surfaces from the table, and a test-only kind added by one table entry."""
import math
import subprocess
import sys
import textwrap

import numpy as np
import pytest

from silostudy.dem.wallkinds import KINDS, kind_named, walls_schema
from silostudy.dem.walls import WallSet, wall_closest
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
