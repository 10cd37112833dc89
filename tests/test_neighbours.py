"""The cell-list Verlet search finds exactly the pairs of the O(N^2) definition."""
import numpy as np
import pytest

from silostudy.dem.neighbours import brute_force_pairs, build_pairs, cell_sort


def list_pairs(pos, radius, skin):
    order, cell_of, cell_start, _, dims = cell_sort(pos, 2 * radius.max() + skin)
    p = pos[order]
    r = radius[order]
    row_start, partner = build_pairs(p, r, skin, cell_of, cell_start, dims)
    pairs = set()
    for a in range(len(p)):
        for k in range(row_start[a], row_start[a + 1]):
            i, j = order[a], order[partner[k]]
            pairs.add((min(i, j), max(i, j)))
    return pairs, row_start, partner


@pytest.mark.parametrize("n, box", [(50, 0.02), (800, 0.05), (2000, 0.3)])
@pytest.mark.parametrize("poly", [False, True])
def test_cell_list_equals_brute_force(rng, n, box, poly):
    pos = rng.uniform(0, box, size=(n, 3))
    radius = rng.uniform(1e-3, 3e-3, size=n) if poly else np.full(n, 2.9e-3)
    skin = 1e-3
    found, _, partner = list_pairs(pos, radius, skin)
    assert found == brute_force_pairs(pos, radius, skin)
    assert len(found) == len(partner)  # no duplicates


def test_stray_grain_far_away_does_not_explode_the_grid(rng):
    pos = rng.uniform(0, 0.05, size=(500, 3))
    pos[0] = [100.0, -50.0, 3.0]
    radius = np.full(500, 2.9e-3)
    found, _, _ = list_pairs(pos, radius, 1e-3)
    assert found == brute_force_pairs(pos, radius, 1e-3)


def test_a_row_wider_than_the_first_buffer_is_found_whole(rng):
    # one big grain among 600 small ones: its row holds far more than the 32 partners the
    # one-pass search buffers at first, so the search must retry wider and lose nothing
    pos = rng.uniform(0, 0.03, size=(600, 3))
    pos[0] = [0.015, 0.015, 0.015]
    radius = np.full(600, 1e-3)
    radius[0] = 8e-3
    found, row_start, partner = list_pairs(pos, radius, 5e-4)
    assert found == brute_force_pairs(pos, radius, 5e-4)
    assert np.diff(row_start).max() > 32
    assert len(found) == len(partner)


def test_reordered_is_fancy_indexing_for_every_shape_a_grain_array_has():
    from silostudy.dem.neighbours import reordered
    rng = np.random.default_rng(5)
    n = 50
    order = rng.permutation(n)[:40]                      # a re-sort that also drops grains
    arrays = [rng.normal(size=n), rng.normal(size=(n, 3)), rng.normal(size=(n, 2, 3)),
              np.zeros((n, 0, 3)), np.arange(n, dtype=np.int64),
              rng.normal(size=(3, n)).T]                 # not C-contiguous
    for a in arrays:
        out = reordered(a, order)
        assert out.dtype == a.dtype and out.flags.c_contiguous
        np.testing.assert_array_equal(out, a[order])
