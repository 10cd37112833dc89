"""silostudy.plots.movie: the slice through the packing and the GIF (frames, timing, the page)."""
import base64
import re

import numpy as np
import pytest
import xarray as xr
from PIL import Image

from silostudy.plots.movie import movie_page, render_movie, slice_of
from silostudy.validate import ConfigError

R = 2.9e-3


def snapshots(path, times, shift=0.004):
    """Grains on a lattice in a silo of radius 2 cm; frame k moves them down by k * shift."""
    xs = np.arange(-0.016, 0.017, 2 * R)
    zs = np.arange(R, 0.05, 2 * R)
    x, z = np.meshgrid(xs, zs)
    base = np.c_[x.ravel(), np.zeros(x.size), z.ravel()]
    pos = np.array([base - [0, 0, k * shift] for k in range(len(times))]).reshape(
        len(times), base.shape[0], 3)
    vel = np.zeros_like(pos)
    vel[..., 2] = -np.linspace(0, 1, base.shape[0])
    ds = xr.Dataset({"position": (("time", "grain", "xyz"), pos),
                     "velocity": (("time", "grain", "xyz"), vel)},
                    coords={"time": np.asarray(times)},
                    attrs={"grain_radius": R, "silo_radius": 0.02, "silo_height": 0.1,
                           "orifice_diameter": 0.012, "rotation_frequency": 0.5})
    ds.to_netcdf(path)
    return path


def test_slice_keeps_grains_cut_by_the_plane_with_their_cross_sections():
    pos = np.array([[0, 0, 0], [0, 0.5 * R, 0], [0, -0.99 * R, 0], [0, R, 0], [0, 2 * R, 0],
                    [np.nan, np.nan, np.nan]])
    idx, radii = slice_of(pos, R)
    assert list(idx) == [0, 1, 2]
    np.testing.assert_allclose(radii, [R, np.sqrt(0.75) * R, np.sqrt(1 - 0.99**2) * R])


def test_gif_has_one_frame_per_snapshot_at_real_time(tmp_path):
    snap = snapshots(tmp_path / "snapshots.nc", [0.1, 0.2, 0.3, 0.4, 0.5])
    gif = render_movie(snap, tmp_path / "m.gif")
    im = Image.open(gif)
    assert im.n_frames == 5
    assert im.info["duration"] == pytest.approx(100, abs=1)   # ms: 0.1 s per snapshot
    frames = []
    for k in (0, 4):
        im.seek(k)
        frames.append(np.asarray(im.convert("RGB")).astype(int))
    # the grains moved down between the first and the last frame, so the pictures differ
    assert np.mean(np.any(frames[0] != frames[1], axis=2)) > 0.01
    assert not list(tmp_path.glob("*.partial*"))


def test_dense_snapshots_play_slowed_down_at_the_frame_rate_cap(tmp_path):
    snap = snapshots(tmp_path / "snapshots.nc", [0.01, 0.02, 0.03])
    im = Image.open(render_movie(snap, tmp_path / "m.gif", max_fps=20.0))
    assert im.info["duration"] == pytest.approx(50, abs=1)    # 20 fps, not 100


def test_page_embeds_the_gif_byte_for_byte(tmp_path):
    snap = snapshots(tmp_path / "snapshots.nc", [0.1, 0.2])
    gif = render_movie(snap, tmp_path / "m.gif")
    page = movie_page(gif, tmp_path / "m.html", title="D = 12 mm")
    data = re.search(r"data:image/gif;base64,([A-Za-z0-9+/=]+)", page.read_text()).group(1)
    assert base64.b64decode(data) == gif.read_bytes()


def test_missing_or_empty_snapshots_are_refused(tmp_path):
    with pytest.raises(ConfigError, match="no such snapshot file"):
        render_movie(tmp_path / "nope.nc", tmp_path / "m.gif")
    empty = snapshots(tmp_path / "empty.nc", [])
    with pytest.raises(ConfigError, match="no snapshots"):
        render_movie(empty, tmp_path / "m.gif")
