"""The fused step loop (Numba, parallel over grains): drift, forces, kick, for many steps per call.

`advance` returns early, after a drift, as soon as some grain has moved more than half the skin
since the last neighbour-list build; the caller rebuilds the list and calls again with
`start_mid=True`, which finishes that step (forces and kick) before going on. So a run is the same
sequence of operations however it is cut into calls (the basis of bit-identical resume).
"""
from __future__ import annotations

from numba import prange

from .jit import kernel

from .integrate import drift, rotate_quaternions
from .pairs import pair_row
from .walls import wall_forces_on_grain


@kernel(parallel=True)
def compute_forces(dt, gx, gy, gz, y_eff, g_eff, beta, mu,
                   pos, vpred, wpred, force, torque, radius, mass,
                   row_start, partner, pair_xi, acc, store, pair_force, pair_half,
                   wall_kind, wall_point, wall_normal, wall_r_in, wall_r_out, wall_omega, wall_xi,
                   wall_force, dissipated, vel, inv_mass, kick_dt, mono_r_eff, mono_m_eff, track,
                   wall_near):
    """F and T on every grain at the current positions; adds each grain's dissipation (J).

    `acc` has one (n, 6) accumulator per block of rows (its first axis fixes the blocks). With
    kick_dt > 0 the second half-kick v += kick_dt/2 F/m is fused into the same pass. With
    `track` false no dissipation is booked; mono_r_eff > 0: all grains alike (see pair_row);
    `wall_near[i]`: the walls grain i may touch before the next list build (walls.walls_near).
    """
    n = pos.shape[0]
    blocks = acc.shape[0]
    for b in prange(blocks):
        lo = b * n // blocks
        hi = (b + 1) * n // blocks
        a = acc[b]
        a[:, :] = 0.0
        for i in range(lo, hi):
            d = pair_row(i, pos, vpred, wpred, radius, mass, row_start, partner,
                                      pair_xi, a, store, pair_force, pair_half, y_eff, g_eff,
                                      beta, mu, dt, mono_r_eff, mono_m_eff, track)
            if track:
                dissipated[i] += d
    for i in prange(n):
        fx = 0.0
        fy = 0.0
        fz = 0.0
        tx = 0.0
        ty = 0.0
        tz = 0.0
        for b in range(blocks):
            fx += acc[b, i, 0]
            fy += acc[b, i, 1]
            fz += acc[b, i, 2]
            tx += acc[b, i, 3]
            ty += acc[b, i, 4]
            tz += acc[b, i, 5]
        if wall_near[i] != 0:
            wfx, wfy, wfz, wtx, wty, wtz, d = wall_forces_on_grain(
                i, pos, vpred, wpred, radius, mass, wall_kind, wall_point, wall_normal, wall_r_in,
                wall_r_out, wall_omega, wall_xi, wall_force, y_eff, g_eff, beta, mu, dt, track,
                wall_near[i])
            fx += wfx
            fy += wfy
            fz += wfz
            tx += wtx
            ty += wty
            tz += wtz
            if track:
                dissipated[i] += d
        m = mass[i]
        fx += m * gx
        fy += m * gy
        fz += m * gz
        force[i, 0] = fx
        force[i, 1] = fy
        force[i, 2] = fz
        torque[i, 0] = tx
        torque[i, 1] = ty
        torque[i, 2] = tz
        if kick_dt > 0.0:
            h = 0.5 * kick_dt * inv_mass[i]
            vel[i, 0] += h * fx
            vel[i, 1] += h * fy
            vel[i, 2] += h * fz


@kernel(parallel=True)
def advance(nsteps, start_mid, dt, gx, gy, gz, y_eff, g_eff, beta, mu, limit2,
            pos, vel, omega, vpred, wpred, force, torque, radius, mass, inv_mass, inv_inertia,
            pos_build, row_start, partner, pair_xi, acc, store, pair_force, pair_half,
            wall_kind, wall_point, wall_normal, wall_r_in, wall_r_out, wall_omega, wall_xi,
            wall_force, dissipated, quat, mono_r_eff, mono_m_eff, track, wall_near):
    """Run up to `nsteps` steps. Returns (steps completed, True if stopped for a rebuild)."""
    n = pos.shape[0]
    done = 0
    for s in range(nsteps):
        if s > 0 or not start_mid:
            moved = 0
            for i in prange(n):
                moved += drift(i, dt, pos, vel, omega, vpred, wpred, force, torque, inv_mass,
                               inv_inertia, pos_build, limit2)
            if quat.shape[0] > 0:
                rotate_quaternions(quat, omega, dt)
            if moved > 0:
                return done, True
        compute_forces(dt, gx, gy, gz, y_eff, g_eff, beta, mu, pos, vpred, wpred, force, torque,
                       radius, mass, row_start, partner, pair_xi, acc, store, pair_force,
                       pair_half, wall_kind, wall_point, wall_normal, wall_r_in,
                       wall_r_out, wall_omega, wall_xi, wall_force, dissipated, vel, inv_mass, dt,
                       mono_r_eff, mono_m_eff, track, wall_near)
        done += 1
    return done, False
