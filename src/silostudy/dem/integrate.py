"""Time integration (Numba kernels): velocity Verlet for translation, Fincham leap-frog for rotation.

One step from t to t + dt, per grain:

    drift:  v(t+dt/2) = v(t) + dt/2 F(t)/m;   x(t+dt) = x(t) + dt v(t+dt/2)
            w(t+dt/2) = w(t-dt/2) + dt T(t)/I                       (leap-frog on angular velocity)
            predicted v(t+dt) = v(t+dt/2) + dt/2 F(t)/m,  w(t+dt) = w(t+dt/2) + dt/2 T(t)/I
            (velocity-dependent contact forces at t + dt use these predictions)
    forces: F(t+dt), T(t+dt) from x(t+dt) and the predicted velocities
    kick:   v(t+dt) = v(t+dt/2) + dt/2 F(t+dt)/m     (fused into the force pass, dem.stepper)

`omega` holds w at the half step; the full-step estimate w(t) = w(t-dt/2) + dt/2 T(t)/I is what
outputs report. Orientation quaternions are integrated only when a scene asks for them.
"""
from __future__ import annotations

import math

from numba import prange

from .jit import kernel
from .state import V_PRED, W_PRED


@kernel(inline="always")
def drift(i, dt, pos, vel, omega, pred, force, torque, inv_mass, inv_inertia, pos_split,
          near_limit2):
    """Advance grain i by one drift; returns 1 when it moved more than sqrt(near_limit2) since
    the split into near pairs, else 0. (Arrays, not the grain bundle: it is inlined into a
    prange loop, see dem.stepper.)"""
    h = 0.5 * dt * inv_mass[i]
    hi = dt * inv_inertia[i]
    shifted = 0.0
    for k in range(3):
        a = h * force[i, k]
        v = vel[i, k] + a
        vel[i, k] = v
        x = pos[i, k] + dt * v
        pos[i, k] = x
        pred[i, V_PRED + k] = v + a
        w = omega[i, k] + hi * torque[i, k]
        omega[i, k] = w
        pred[i, W_PRED + k] = w + 0.5 * hi * torque[i, k]
        s = x - pos_split[i, k]
        shifted += s * s
    return 1 if shifted > near_limit2 else 0


@kernel(parallel=True)
def rotate_quaternions(quat, omega, dt):
    """q(t+dt) = exp(dt/2 w) q(t) with w the half-step angular velocity (space frame), renormalised
    (each grain's alone: in parallel over the grains)."""
    n = quat.shape[0]
    for i in prange(n):
        wx = omega[i, 0]
        wy = omega[i, 1]
        wz = omega[i, 2]
        wn = math.sqrt(wx * wx + wy * wy + wz * wz)
        if wn == 0.0:
            continue
        half = 0.5 * wn * dt
        s = math.sin(half) / wn
        c = math.cos(half)
        dw, dx, dy, dz = c, s * wx, s * wy, s * wz
        qw, qx, qy, qz = quat[i, 0], quat[i, 1], quat[i, 2], quat[i, 3]
        rw = dw * qw - dx * qx - dy * qy - dz * qz
        rx = dw * qx + dx * qw + dy * qz - dz * qy
        ry = dw * qy - dx * qz + dy * qw + dz * qx
        rz = dw * qz + dx * qy - dy * qx + dz * qw
        norm = math.sqrt(rw * rw + rx * rx + ry * ry + rz * rz)
        quat[i, 0] = rw / norm
        quat[i, 1] = rx / norm
        quat[i, 2] = ry / norm
        quat[i, 3] = rz / norm
