"""The silo's walls and the initial placement of grains in it.

The bottom is the plane z = 0, the silo axis is the z axis. The orifice of diameter D is a hole
centred in the bottom plate; its rim is a real edge contact (see dem.walls). A closed bottom (the
plug of the fill) is the same plate without a hole, so no rim test is paid for.
"""
from __future__ import annotations

import math

import numpy as np

from ..dem.walls import WallSet
from ..validate import ConfigError

BOTTOM = 0  # index of the bottom plate in the silo's WallSet
LATERAL = 1


def silo_walls(radius: float, orifice_diameter: float = 0.0, omega: float = 0.0,
               rim_sides: int | None = None) -> WallSet:
    """Bottom plate (hole of diameter `orifice_diameter`, rotating at `omega` rad/s about +z) and
    the lateral cylinder of `radius` (m) at rest. With `rim_sides` the hole is the regular
    polygon of that many sides inscribed in the circle (a mesh's orifice)."""
    walls = WallSet()
    if rim_sides and orifice_diameter > 0:
        walls.add("polygon_plane", (0.0, 0.0, 0.0), (0.0, 0.0, 1.0),
                  (0.5 * orifice_diameter, math.inf, float(rim_sides)), omega)
    else:
        walls.add_plate((0.0, 0.0, 0.0), (0.0, 0.0, 1.0), r_in=0.5 * orifice_diameter,
                        omega=omega)
    walls.add_cylinder((0.0, 0.0, 0.0), (0.0, 0.0, 1.0), radius)
    return walls


def walls_of(attrs: dict) -> tuple[WallSet, tuple[float, float, float]]:
    """The walls of a snapshot file and the scene's extent (r_max, h_lo, h_hi) in m: from its
    `walls` attribute (scene entries, as WallSet.to_docs writes them), or, for a silo file
    without one, the silo's own walls."""
    import json
    rc = float(attrs.get("silo_radius", np.nan))
    height = float(attrs.get("silo_height", np.nan))
    if "walls" in attrs:
        walls = WallSet.from_docs(json.loads(attrs["walls"]))
    else:
        walls = silo_walls(rc, float(attrs.get("orifice_diameter", 0.0)))
    return walls, (rc, 0.0, height)


def _layer(grain_radius: float, silo_radius: float, gap: float):
    spacing = 2.0 * grain_radius * (1.0 + 2.0 * gap)
    reach = silo_radius - grain_radius * (1.0 + gap)
    k = np.arange(-int(reach / spacing), int(reach / spacing) + 1) * spacing
    x, y = np.meshgrid(k, k, indexing="ij")
    inside = x ** 2 + y ** 2 <= reach ** 2
    return np.c_[x[inside], y[inside]], spacing


def lattice_capacity(grain_radius: float, silo_radius: float, height: float,
                     gap: float = 0.03) -> int:
    """How many grains the initial lattice holds below `height` in a silo of `silo_radius`."""
    layer, spacing = _layer(grain_radius, silo_radius, gap)
    layers = int(np.floor((height - 2.0 * grain_radius * (1.0 + gap)) / spacing)) + 1
    return len(layer) * max(layers, 0)


def lattice_in_cylinder(count: int, grain_radius: float, silo_radius: float, height: float,
                        seed: int, gap: float = 0.03) -> np.ndarray:
    """`count` non-overlapping centres on the lowest sites of a jittered cubic lattice in the silo.

    Raises ConfigError when fewer than `count` sites fit below `height`.
    """
    rng = np.random.default_rng(seed)
    layer, spacing = _layer(grain_radius, silo_radius, gap)
    per_layer = len(layer)
    capacity = lattice_capacity(grain_radius, silo_radius, height, gap)
    if capacity < count:
        raise ConfigError(f"key 'grains.count': {count} grains cannot be placed in the silo "
                          f"(radius {silo_radius} m, height {height} m); allowed: at most "
                          f"{capacity} for this grain size")
    n_layers = -(-count // per_layer)
    z = grain_radius * (1.0 + gap) + np.arange(n_layers) * spacing
    pos = np.concatenate([np.c_[layer, np.full(per_layer, zz)] for zz in z])
    # the top layer is partly filled: pick its sites at random
    full = (n_layers - 1) * per_layer
    top = full + rng.choice(per_layer, size=count - full, replace=False)
    pos = np.concatenate([pos[:full], pos[np.sort(top)]])
    pos += rng.uniform(-gap, gap, size=pos.shape) * grain_radius
    return pos
