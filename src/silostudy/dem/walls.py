"""Walls as flat arrays, and the grain-wall contact kernel (Numba).

Two kinds of wall, each optionally rotating about its own axis at angular speed `omega` (rad/s):

- PLATE: the plane through `point` with unit normal `normal`, restricted to the annulus
  r_in <= rho <= r_out around `point` (rho measured in the plane). r_in = 0 and r_out = inf is an
  infinite plane. The closest point of the annulus to the grain's centre is on the face or, when
  the centre is over the hole, on the circular rim (the orifice edge): one contact per plate.
  The rim test is only made when the plate has a hole (r_in > 0) or an outer edge.
- CYLINDER: the inside of the infinite cylinder of radius `r_out` about the axis through `point`
  along `normal`.

The wall velocity at the contact point c is omega * normal x (c - point).
"""
from __future__ import annotations

import math

import numpy as np
from numba import prange

from .jit import kernel

from .contact import elastic_energy, hertz_mindlin

PLATE = 0
CYLINDER = 1


class WallSet:
    """The walls of a scene as arrays the kernels read (structure of arrays)."""

    def __init__(self) -> None:
        self._rows: list[tuple[int, tuple, tuple, float, float, float]] = []

    def add_plate(self, point, normal, r_in: float = 0.0, r_out: float = math.inf,
                  omega: float = 0.0) -> int:
        """Add a plate; returns its index. Lengths in m, omega in rad/s about `normal`."""
        self._rows.append((PLATE, tuple(point), _unit(normal), r_in, r_out, omega))
        return len(self._rows) - 1

    def add_cylinder(self, point, axis, radius: float, omega: float = 0.0) -> int:
        """Add a lateral cylinder (grains inside); returns its index."""
        self._rows.append((CYLINDER, tuple(point), _unit(axis), 0.0, radius, omega))
        return len(self._rows) - 1

    def __len__(self) -> int:
        return len(self._rows)

    def arrays(self):
        """(kind, point, normal, r_in, r_out, omega) as numpy arrays, one row a wall."""
        w = len(self._rows)
        kind = np.array([r[0] for r in self._rows], dtype=np.int64).reshape(w)
        point = np.array([r[1] for r in self._rows], dtype=np.float64).reshape(w, 3)
        normal = np.array([r[2] for r in self._rows], dtype=np.float64).reshape(w, 3)
        r_in = np.array([r[3] for r in self._rows], dtype=np.float64).reshape(w)
        r_out = np.array([r[4] for r in self._rows], dtype=np.float64).reshape(w)
        omega = np.array([r[5] for r in self._rows], dtype=np.float64).reshape(w)
        return kind, point, normal, r_in, r_out, omega


def _unit(v) -> tuple[float, float, float]:
    a = np.asarray(v, dtype=float)
    return tuple((a / np.linalg.norm(a)).tolist())


@kernel(inline="always")
def closest_point(kind, px, py, pz, ax, ay, az, r_in, r_out, x, y, z):
    """Closest point (cx, cy, cz) of a wall to the point (x, y, z); valid=False when none."""
    dx = x - px
    dy = y - py
    dz = z - pz
    h = dx * ax + dy * ay + dz * az
    qx = dx - h * ax
    qy = dy - h * ay
    qz = dz - h * az
    rho = math.sqrt(qx * qx + qy * qy + qz * qz)
    if kind == PLATE:
        if rho < r_in:
            if rho == 0.0:
                # centre on the axis: every rim point is as close; take one (measure zero)
                ex, ey, ez = (1.0, 0.0, 0.0) if abs(ax) < 0.9 else (0.0, 1.0, 0.0)
                e_h = ex * ax + ey * ay + ez * az
                qx, qy, qz = ex - e_h * ax, ey - e_h * ay, ez - e_h * az
                rho = math.sqrt(qx * qx + qy * qy + qz * qz)
            s = r_in / rho
            return px + s * qx, py + s * qy, pz + s * qz, True
        if rho > r_out:
            s = r_out / rho
            return px + s * qx, py + s * qy, pz + s * qz, True
        return px + qx, py + qy, pz + qz, True
    # cylinder, from inside
    if rho == 0.0:
        return 0.0, 0.0, 0.0, False
    s = r_out / rho
    return px + h * ax + s * qx, py + h * ay + s * qy, pz + h * az + s * qz, True


@kernel(inline="always")
def _release(i, w, wall_xi, wall_force, store):
    """No contact of grain i with wall w: clear its spring (and stored force) if set."""
    if wall_xi[i, w, 0] != 0.0 or wall_xi[i, w, 1] != 0.0 or wall_xi[i, w, 2] != 0.0:
        wall_xi[i, w, 0] = 0.0
        wall_xi[i, w, 1] = 0.0
        wall_xi[i, w, 2] = 0.0
    if store:
        wall_force[i, w, 0] = 0.0
        wall_force[i, w, 1] = 0.0
        wall_force[i, w, 2] = 0.0


@kernel(parallel=True)
def walls_near(pos_build, radius, margin, wall_kind, wall_point, wall_normal, wall_r_in,
               wall_r_out, wall_xi, wall_force, near):
    """At a neighbour-list build: near[i] gets bit w set when grain i is within its radius plus
    `margin` (half the skin) of wall w. Until the next build no grain moves more than half the
    skin, so no other grain-wall pair can touch, and those pairs' springs (and stored forces) are
    cleared here. Walls only turn about their own axis, which leaves their shape in place."""
    store = wall_force.shape[0] > 0
    for i in prange(pos_build.shape[0]):
        bits = 0
        for w in range(wall_kind.shape[0]):
            cx, cy, cz, valid = closest_point(
                wall_kind[w], wall_point[w, 0], wall_point[w, 1], wall_point[w, 2],
                wall_normal[w, 0], wall_normal[w, 1], wall_normal[w, 2], wall_r_in[w],
                wall_r_out[w], pos_build[i, 0], pos_build[i, 1], pos_build[i, 2])
            dx = pos_build[i, 0] - cx
            dy = pos_build[i, 1] - cy
            dz = pos_build[i, 2] - cz
            reach = radius[i] + margin
            if not valid or dx * dx + dy * dy + dz * dz < reach * reach:
                bits |= 1 << w
            else:
                _release(i, w, wall_xi, wall_force, store)
        near[i] = bits


@kernel(inline="always")
def wall_forces_on_grain(i, pos, vpred, wpred, radius, mass, wall_kind, wall_point, wall_normal,
                         wall_r_in, wall_r_out, wall_omega, wall_xi, wall_force, y_eff, g_eff,
                         beta, mu, dt, track, near):
    """Force, torque and dissipated energy on grain i from the walls it is near (bit w of
    `near`, see walls_near); updates wall_xi[i].

    When `wall_force` has rows (a scene asked for contact output) the force of each wall on the
    grain is stored there too.
    """
    store = wall_force.shape[0] > 0
    fx = 0.0
    fy = 0.0
    fz = 0.0
    tx = 0.0
    ty = 0.0
    tz = 0.0
    diss = 0.0
    x = pos[i, 0]
    y = pos[i, 1]
    z = pos[i, 2]
    r = radius[i]
    for w in range(wall_kind.shape[0]):
        if (near >> w) & 1 == 0:
            continue
        px = wall_point[w, 0]
        py = wall_point[w, 1]
        pz = wall_point[w, 2]
        ax = wall_normal[w, 0]
        ay = wall_normal[w, 1]
        az = wall_normal[w, 2]
        # cheap rejections: distance to a plate's plane, to a cylinder's axis
        dx = x - px
        dy = y - py
        dz = z - pz
        h = dx * ax + dy * ay + dz * az
        if wall_kind[w] == PLATE:
            if h >= r or h <= -r:
                _release(i, w, wall_xi, wall_force, store)
                continue
        else:
            rho2 = dx * dx + dy * dy + dz * dz - h * h
            inner = wall_r_out[w] - r
            if inner > 0.0 and rho2 < inner * inner:
                _release(i, w, wall_xi, wall_force, store)
                continue
        cx, cy, cz, valid = closest_point(wall_kind[w], px, py, pz, ax, ay, az, wall_r_in[w],
                                          wall_r_out[w], x, y, z)
        ddx = x - cx
        ddy = y - cy
        ddz = z - cz
        dist2 = ddx * ddx + ddy * ddy + ddz * ddz
        if not valid or dist2 >= r * r or dist2 == 0.0:
            _release(i, w, wall_xi, wall_force, store)
            continue
        dist = math.sqrt(dist2)
        nx = ddx / dist
        ny = ddy / dist
        nz = ddz / dist
        overlap = r - dist
        # branch vector from the centre to the contact point: -dist * n
        bx = -dist * nx
        by = -dist * ny
        bz = -dist * nz
        # grain velocity at the contact point
        vx = vpred[i, 0] + wpred[i, 1] * bz - wpred[i, 2] * by
        vy = vpred[i, 1] + wpred[i, 2] * bx - wpred[i, 0] * bz
        vz = vpred[i, 2] + wpred[i, 0] * by - wpred[i, 1] * bx
        om = wall_omega[w]
        if om != 0.0:
            rx = cx - px
            ry = cy - py
            rz = cz - pz
            vx -= om * (ay * rz - az * ry)
            vy -= om * (az * rx - ax * rz)
            vz -= om * (ax * ry - ay * rx)
        gx, gy, gz, xix, xiy, xiz, d = hertz_mindlin(
            nx, ny, nz, overlap, r, mass[i], y_eff, g_eff, beta, mu, vx, vy, vz,
            wall_xi[i, w, 0], wall_xi[i, w, 1], wall_xi[i, w, 2], dt, track)
        wall_xi[i, w, 0] = xix
        wall_xi[i, w, 1] = xiy
        wall_xi[i, w, 2] = xiz
        if store:
            wall_force[i, w, 0] = gx
            wall_force[i, w, 1] = gy
            wall_force[i, w, 2] = gz
        fx += gx
        fy += gy
        fz += gz
        tx += by * gz - bz * gy
        ty += bz * gx - bx * gz
        tz += bx * gy - by * gx
        diss += d
    return fx, fy, fz, tx, ty, tz, diss


@kernel(inline="always")
def _wall_overlap(i, w, pos, radius, wall_kind, wall_point, wall_normal, wall_r_in, wall_r_out):
    cx, cy, cz, valid = closest_point(
        wall_kind[w], wall_point[w, 0], wall_point[w, 1], wall_point[w, 2], wall_normal[w, 0],
        wall_normal[w, 1], wall_normal[w, 2], wall_r_in[w], wall_r_out[w],
        pos[i, 0], pos[i, 1], pos[i, 2])
    if not valid:
        return 0.0
    dx = pos[i, 0] - cx
    dy = pos[i, 1] - cy
    dz = pos[i, 2] - cz
    return max(0.0, radius[i] - math.sqrt(dx * dx + dy * dy + dz * dz))


@kernel()
def wall_elastic_energy(pos, radius, wall_kind, wall_point, wall_normal, wall_r_in, wall_r_out,
                        wall_xi, y_eff, g_eff):
    """Elastic energy (J) stored in all grain-wall contacts."""
    e = 0.0
    for i in range(pos.shape[0]):
        for w in range(wall_kind.shape[0]):
            d = _wall_overlap(i, w, pos, radius, wall_kind, wall_point, wall_normal, wall_r_in,
                              wall_r_out)
            if d > 0.0:
                e += elastic_energy(d, radius[i], y_eff, g_eff, wall_xi[i, w, 0],
                                    wall_xi[i, w, 1], wall_xi[i, w, 2])
    return e


@kernel()
def wall_max_overlap(pos, radius, wall_kind, wall_point, wall_normal, wall_r_in, wall_r_out):
    """Largest grain-wall overlap (m)."""
    m = 0.0
    for i in range(pos.shape[0]):
        for w in range(wall_kind.shape[0]):
            m = max(m, _wall_overlap(i, w, pos, radius, wall_kind, wall_point, wall_normal,
                                     wall_r_in, wall_r_out))
    return m


@kernel()
def wall_max_approach(pos, vel, radius, wall_kind, wall_point, wall_normal, wall_r_in, wall_r_out,
                      wall_omega, near):
    """Fastest normal approach (m/s) of a grain to a wall it is near (bit w of near[i]), the wall's
    surface velocity at the closest point included."""
    worst = 0.0
    for i in range(pos.shape[0]):
        if near[i] == 0:
            continue
        for w in range(wall_kind.shape[0]):
            if (near[i] >> w) & 1 == 0:
                continue
            px = wall_point[w, 0]
            py = wall_point[w, 1]
            pz = wall_point[w, 2]
            ax = wall_normal[w, 0]
            ay = wall_normal[w, 1]
            az = wall_normal[w, 2]
            cx, cy, cz, valid = closest_point(wall_kind[w], px, py, pz, ax, ay, az, wall_r_in[w],
                                              wall_r_out[w], pos[i, 0], pos[i, 1], pos[i, 2])
            if not valid:
                continue
            dx = pos[i, 0] - cx
            dy = pos[i, 1] - cy
            dz = pos[i, 2] - cz
            dist = math.sqrt(dx * dx + dy * dy + dz * dz)
            if dist == 0.0:
                continue
            om = wall_omega[w]
            rx = cx - px
            ry = cy - py
            rz = cz - pz
            vx = vel[i, 0] - om * (ay * rz - az * ry)
            vy = vel[i, 1] - om * (az * rx - ax * rz)
            vz = vel[i, 2] - om * (ax * ry - ay * rx)
            vn = (vx * dx + vy * dy + vz * dz) / dist
            if -vn > worst:
                worst = -vn
    return worst


@kernel()
def first_wall_overlap(pos, radius, wall_kind, wall_point, wall_normal, wall_r_in, wall_r_out,
                       tolerance):
    """(grain, wall, overlap in m) of the first grain that overlaps a wall by more than
    `tolerance`, or (-1, -1, 0.0)."""
    for i in range(pos.shape[0]):
        for w in range(wall_kind.shape[0]):
            d = _wall_overlap(i, w, pos, radius, wall_kind, wall_point, wall_normal, wall_r_in,
                              wall_r_out)
            if d > tolerance:
                return i, w, d
    return -1, -1, 0.0
