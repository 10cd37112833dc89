"""Neighbour search in O(N): cell lists, grains sorted by cell, half Verlet lists with a skin.

The list is stored as CSR: pairs of row i (i < j) are `partner[row_start[i]:row_start[i+1]]`.
Tangential springs live in arrays aligned with the list and are carried over at every rebuild.
"""
from __future__ import annotations

import math

import numpy as np
from numba import prange

from .jit import kernel


@kernel()
def split_at_height(pos, z):
    """The grains at or above height z (m) and those below it: (keep, gone), indices in order
    (a NaN height keeps its grain). One compiled pass where NumPy took five operations, each
    slow the first time after a step's kernels have filled the caches."""
    n = pos.shape[0]
    below = 0
    for i in range(n):
        if pos[i, 2] < z:
            below += 1
    keep = np.empty(n - below, dtype=np.int64)
    gone = np.empty(below, dtype=np.int64)
    a = 0
    b = 0
    for i in range(n):
        if pos[i, 2] < z:
            gone[b] = i
            b += 1
        else:
            keep[a] = i
            a += 1
    return keep, gone


@kernel()
def cell_sort(pos, cell_size):
    """Order of grains sorted by cell, and the cell grid.

    Returns (order, cell_of_sorted, cell_start, origin, dims): `order[a]` is the current index of the
    grain that goes to place a; cells are cubes of side at least `cell_size` (m) on a grid starting
    at `origin` (the side grows when stray grains would make the grid larger than ~8 cells a grain).
    Raises ValueError when a coordinate is NaN or infinite (it has no cell: the grid would be
    written out of bounds). Serial (stable: grains keep their order within a cell): in parallel,
    on two hardware threads of one core, it took ~95 us against ~55 for 4000 grains.
    """
    n = pos.shape[0]
    origin = np.empty(3)
    dims = np.empty(3, dtype=np.int64)
    lows = np.full(3, np.inf)
    highs = np.full(3, -np.inf)
    finite = True
    for i in range(n):
        for k in range(3):
            v = pos[i, k]
            if v < lows[k]:
                lows[k] = v
            if v > highs[k]:
                highs[k] = v
            finite = finite and abs(v) < np.inf
    if not finite:
        raise ValueError("a grain's position is NaN or infinite at a neighbour-list build")
    extent = np.zeros(3)
    for k in range(3):
        if n > 0:
            extent[k] = highs[k] - lows[k]
    # a few stray grains far away must not blow up the grid: at most ~8 cells per grain
    max_cells = 8 * n + 1000
    while (extent[0] / cell_size + 1) * (extent[1] / cell_size + 1) * (extent[2] / cell_size + 1) \
            > max_cells:
        cell_size *= 1.25
    for k in range(3):
        lo = lows[k]
        hi = highs[k]
        if n == 0:
            lo = 0.0
            hi = 0.0
        origin[k] = lo - 1e-9
        dims[k] = max(1, int((hi - origin[k]) / cell_size) + 1)
    ncell = dims[0] * dims[1] * dims[2]
    cell = np.empty(n, dtype=np.int64)
    count = np.zeros(ncell + 1, dtype=np.int64)
    for i in range(n):
        cx = min(int((pos[i, 0] - origin[0]) / cell_size), dims[0] - 1)
        cy = min(int((pos[i, 1] - origin[1]) / cell_size), dims[1] - 1)
        cz = min(int((pos[i, 2] - origin[2]) / cell_size), dims[2] - 1)
        c = (cz * dims[1] + cy) * dims[0] + cx
        cell[i] = c
        count[c + 1] += 1
    for c in range(ncell):
        count[c + 1] += count[c]
    cell_start = count.copy()
    fill = count[:-1].copy()
    order = np.empty(n, dtype=np.int64)
    for i in range(n):
        c = cell[i]
        order[fill[c]] = i
        fill[c] += 1
    cell_of_sorted = np.empty(n, dtype=np.int64)
    for a in range(n):
        cell_of_sorted[a] = cell[order[a]]
    return order, cell_of_sorted, cell_start, origin, dims


@kernel(inline="always")
def _displacements(lo, hi, pos, pos_build, wall_room, pad):
    """Over grains lo..hi-1: the box of the displacements since the build (lo0, hi0, lo1, hi1,
    lo2, hi2), the largest squared displacement, and whether a grain reaches a wall not marked
    near it now and within `pad` more (1 or 0 each)."""
    lo0 = lo1 = lo2 = np.inf
    hi0 = hi1 = hi2 = -np.inf
    far2 = 0.0
    wall_now = 0
    wall_soon = 0
    for i in range(lo, hi):
        d0 = pos[i, 0] - pos_build[i, 0]
        d1 = pos[i, 1] - pos_build[i, 1]
        d2 = pos[i, 2] - pos_build[i, 2]
        lo0 = min(lo0, d0)
        hi0 = max(hi0, d0)
        lo1 = min(lo1, d1)
        hi1 = max(hi1, d1)
        lo2 = min(lo2, d2)
        hi2 = max(hi2, d2)
        moved2 = d0 * d0 + d1 * d1 + d2 * d2
        far2 = max(far2, moved2)
        room = wall_room[i]
        wall_now |= 1 if moved2 >= room * room else 0
        room -= pad * (1.0 + 1e-6)       # (a margin for the rounding: see `limit` below)
        wall_soon |= 1 if room <= 0.0 or moved2 >= room * room else 0
    return lo0, hi0, lo1, hi1, lo2, hi2, far2, wall_now, wall_soon


@kernel(inline="always")
def _spread(lo, hi, pos, pos_build, c0, c1, c2):
    """The largest squared distance of grains lo..hi-1's displacements from (c0, c1, c2)."""
    spread2 = 0.0
    for i in range(lo, hi):
        e0 = pos[i, 0] - pos_build[i, 0] - c0
        e1 = pos[i, 1] - pos_build[i, 1] - c1
        e2 = pos[i, 2] - pos_build[i, 2] - c2
        spread2 = max(spread2, e0 * e0 + e1 * e1 + e2 * e2)
    return spread2


@kernel(parallel=True)
def list_outdated(pos, pos_build, wall_room, limit2, pad, blocks):
    """Whether the list built at pos_build may miss a contact: (now, soon), 1 or 0 each: at the
    positions pos, and at any positions within `pad` (m) of them, grain by grain (soon = 0
    promises now = 0 there: the rebuilds fall where `now` first says 1, however often it is
    asked). limit2 is (half the skin)^2 (Run.limit2).

    A pair left out of the list was at least a skin apart at the build, so it touches only once
    |d_i - d_j| >= skin, d the grains' displacements since the build. For any point c,
    |d_i - d_j| <= |d_i - c| + |d_j - c| <= 2 max_k |d_k - c|: with c = 0 the usual test (some
    grain moved half the skin); with c the centre of the box that holds every d, a test that a
    flow carrying many grains alike (the jet below an orifice) passes for longer: it moves the
    displacements' cloud more than it widens it. A grain reaches a wall not marked near it only
    once |d_i| >= wall_room[i] (silostudy.dem.walls.walls_near).

    Within `pad` more, max |d - 0| grows by at most pad, and max |d - c| by pad plus the shift of
    the box's centre (at most pad along each axis: sqrt(3) pad).

    In parallel over `blocks` blocks of grains (one a thread; fewer where a block would hold
    under 1024 grains): the bounds are minima, maxima and ors, exact in any order, so the answer
    is the same for any count."""
    n = pos.shape[0]
    blocks = max(1, min(blocks, n // 1024))
    if blocks == 1:
        lo0, hi0, lo1, hi1, lo2, hi2, far2, wall_now, wall_soon = _displacements(
            0, n, pos, pos_build, wall_room, pad)
    else:
        part = np.empty((blocks, 9))
        for b in prange(blocks):
            a0, b0, a1, b1, a2, b2, f2, wn, ws = _displacements(
                b * n // blocks, (b + 1) * n // blocks, pos, pos_build, wall_room, pad)
            part[b, 0] = a0
            part[b, 1] = b0
            part[b, 2] = a1
            part[b, 3] = b1
            part[b, 4] = a2
            part[b, 5] = b2
            part[b, 6] = f2
            part[b, 7] = wn
            part[b, 8] = ws
        lo0, hi0, lo1, hi1, lo2, hi2, far2, now_b, soon_b = part[0]
        for b in range(1, blocks):
            lo0 = min(lo0, part[b, 0])
            hi0 = max(hi0, part[b, 1])
            lo1 = min(lo1, part[b, 2])
            hi1 = max(hi1, part[b, 3])
            lo2 = min(lo2, part[b, 4])
            hi2 = max(hi2, part[b, 5])
            far2 = max(far2, part[b, 6])
            now_b = max(now_b, part[b, 7])
            soon_b = max(soon_b, part[b, 8])
        wall_now = int(now_b)
        wall_soon = int(soon_b)
    c0 = 0.5 * (lo0 + hi0)
    c1 = 0.5 * (lo1 + hi1)
    c2 = 0.5 * (lo2 + hi2)
    if blocks == 1:
        spread2 = _spread(0, n, pos, pos_build, c0, c1, c2)
    else:
        spreads = np.empty(blocks)
        for b in prange(blocks):
            spreads[b] = _spread(b * n // blocks, (b + 1) * n // blocks, pos, pos_build, c0, c1,
                                 c2)
        spread2 = spreads[0]
        for b in range(1, blocks):
            spread2 = max(spread2, spreads[b])
    far = math.sqrt(far2)
    spread = math.sqrt(spread2)
    skin = 2.0 * math.sqrt(limit2)
    # the factors cover the rounding of the displacements and of the build's own test; soon's
    # is wider, so that its promise holds through the rounding of `now` at the later positions
    now = 1 if wall_now or 2.0 * min(far, spread) >= skin * (1.0 - 1e-9) else 0
    soon_reach = 2.0 * min(far + pad, spread + (1.0 + math.sqrt(3.0)) * pad)
    soon = 1 if wall_soon or soon_reach >= skin * (1.0 - 1e-6) else 0
    return now, soon


@kernel(inline="always")
def _scan_row(i, pos, radius, skin, cell_of, cell_start, dims, out, limit):
    """The partners j > i of grain i within reach: the first `limit` go to out[0:limit]; returns
    how many there are (more than `limit` tells the caller to retry with a wider buffer).
    Grains are sorted by cell, so a cell before i's (in the order z, y, x) holds no j > i: only
    i's own cell and the 13 after it are scanned, in the order of a scan of all 27, as five runs
    of grains (the cells along x of a row of cells hold consecutive grains)."""
    c = cell_of[i]
    cx = c % dims[0]
    cy = (c // dims[0]) % dims[1]
    cz = c // (dims[0] * dims[1])
    xi = pos[i, 0]
    yi = pos[i, 1]
    zi = pos[i, 2]
    ri = radius[i]
    m = 0
    for dz in range(0, 2):
        z = cz + dz
        if z >= dims[2]:
            continue
        for dy in range(-1 if dz > 0 else 0, 2):
            y = cy + dy
            if y < 0 or y >= dims[1]:
                continue
            # the cells x-1..x+1 of this (z, y) follow each other, and so do their grains: one
            # run of grains, in the order of a scan of the three cells one by one
            x_lo = max(cx - 1 if dz > 0 or dy > 0 else cx, 0)
            x_hi = min(cx + 1, dims[0] - 1)
            row = (z * dims[1] + y) * dims[0]
            # grains are sorted by cell: only those after i (j > i) are partners
            for j in range(max(cell_start[row + x_lo], i + 1), cell_start[row + x_hi + 1]):
                reach = ri + radius[j] + skin
                ddx = pos[j, 0] - xi
                ddy = pos[j, 1] - yi
                ddz = pos[j, 2] - zi
                # without a branch on the test (it fails for most candidates, unpredictably):
                # every candidate is written to the next free place (out holds limit + 1)
                out[min(m, limit)] = j
                m += 1 if ddx * ddx + ddy * ddy + ddz * ddz < reach * reach else 0
    return m


@kernel(parallel=True)
def build_pairs(pos, radius, skin, cell_of, cell_start, dims):
    """Half Verlet list (CSR) of grains sorted by cell: (row_start, partner).

    One pass over the cells into a buffer of `width` partners per row, then a compaction; a row
    with more partners than that (very polydisperse packings) makes it retry, wider."""
    n = pos.shape[0]
    counts = np.zeros(n + 1, dtype=np.int64)
    width = 32
    while True:
        buf = np.empty((n, width + 1), dtype=np.int32)
        for i in prange(n):
            counts[i + 1] = _scan_row(i, pos, radius, skin, cell_of, cell_start, dims, buf[i],
                                      width)
        widest = 0
        for i in range(n):
            widest = max(widest, counts[i + 1])
        if widest <= width:
            break
        width = widest
    for i in range(n):
        counts[i + 1] += counts[i]
    partner = np.empty(counts[n], dtype=np.int64)
    for i in prange(n):
        start = counts[i]
        for m in range(counts[i + 1] - start):
            partner[start + m] = buf[i, m]
    return counts, partner


@kernel(parallel=True)
def take_rows(src, order, dst):
    """dst[a] = src[order[a]] for rows of 2-D arrays (the grains' arrays re-sorted at a build;
    a parallel copy: at N = 4000 it took less than half the time of NumPy's fancy indexing)."""
    for a in prange(order.shape[0]):
        s = order[a]
        for k in range(src.shape[1]):
            dst[a, k] = src[s, k]


def reordered(a: np.ndarray, order: np.ndarray) -> np.ndarray:
    """a[order] along the first axis, as a new C-contiguous array (any trailing shape)."""
    out = np.empty((order.shape[0],) + a.shape[1:], dtype=a.dtype)
    take_rows(np.ascontiguousarray(a).reshape(a.shape[0], -1), order,
              out.reshape(order.shape[0], -1))
    return out


@kernel(parallel=True)
def carry_history(order, row_start, partner, old_row_start, old_partner, old_xi):
    """Tangential springs of the new list, taken from the old list where the pair persists.

    `order[a]` is the old index of the grain now at a. A pair stored the other way round in the
    old list gets its spring with the opposite sign (xi is the displacement of i relative to j).
    """
    npair = partner.shape[0]
    xi = np.zeros((npair, 3))
    n = row_start.shape[0] - 1
    for a in prange(n):
        oa = order[a]
        for k in range(row_start[a], row_start[a + 1]):
            ob = order[partner[k]]
            if oa < ob:
                lo, hi, sign = oa, ob, 1.0
            else:
                lo, hi, sign = ob, oa, -1.0
            for q in range(old_row_start[lo], old_row_start[lo + 1]):
                if old_partner[q] == hi:
                    xi[k, 0] = sign * old_xi[q, 0]
                    xi[k, 1] = sign * old_xi[q, 1]
                    xi[k, 2] = sign * old_xi[q, 2]
                    break
    return xi


def rows_of(row_start: np.ndarray) -> np.ndarray:
    """The row i of every pair of a CSR list, (pairs,) int64."""
    return np.repeat(np.arange(row_start.shape[0] - 1, dtype=np.int64), np.diff(row_start))


def brute_force_pairs(pos: np.ndarray, radius: np.ndarray, skin: float) -> set[tuple[int, int]]:
    """All pairs (i < j) closer than r_i + r_j + skin, by the O(N^2) definition (tests only)."""
    diff = pos[:, None, :] - pos[None, :, :]
    dist2 = np.einsum("ijk,ijk->ij", diff, diff)
    reach = radius[:, None] + radius[None, :] + skin
    i, j = np.nonzero(np.triu(dist2 < reach ** 2, k=1))
    return set(zip(i.tolist(), j.tolist()))
