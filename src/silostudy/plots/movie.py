"""A short GIF of a discharge: the grains cut by the vertical plane y = 0, coloured by speed.

Each frame is one snapshot; a grain whose centre lies within one radius of the plane is drawn as
its cross-section (a disc of radius sqrt(R^2 - y^2)), so the picture is a true slice through the
packing. One colour scale (0 to the 99th percentile of the speeds over the whole movie) for all
frames. Written with matplotlib's Pillow writer (no ffmpeg needed), atomically.
"""
from __future__ import annotations

import base64
import html
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np
import xarray as xr
from matplotlib.animation import FuncAnimation, PillowWriter
from matplotlib.collections import EllipseCollection

from ..io import atomic_path, write_text
from ..silo.geometry import walls_of
from ..validate import ConfigError
from . import style  # noqa: F401  (backend and look)


def slice_of(position: np.ndarray, radius: float):
    """Indices of the grains cut by y = 0 and the radii of their cross-sections (m)."""
    y = position[:, 1]
    cut = np.isfinite(y) & (np.abs(y) < radius)
    return np.nonzero(cut)[0], np.sqrt(radius**2 - y[cut] ** 2)


def render_movie(snapshots: str | Path, out: str | Path, max_fps: float = 20.0,
                 dpi: int = 90) -> Path:
    """Render `snapshots` (a snapshots.nc) into the GIF `out`; returns its path.

    Plays at real time when the snapshots are at least 1/max_fps apart, slowed down otherwise
    (the title says by how much)."""
    path = Path(snapshots)
    if not path.is_file():
        raise ConfigError(f"no such snapshot file: {path}")
    ds = xr.open_dataset(path)
    if ds.sizes.get("time", 0) == 0:
        raise ConfigError(f"{path} has no snapshots to render")
    a = ds.attrs
    radius, rc, height = float(a["grain_radius"]), float(a["silo_radius"]), float(a["silo_height"])
    orifice, freq = float(a["orifice_diameter"]), float(a["rotation_frequency"])
    times = ds.time.values
    interval = float(np.median(np.diff(times))) if len(times) > 1 else 0.1
    fps = min(max_fps, 1.0 / interval)
    slowdown = 1.0 / (fps * interval)
    position, velocity = ds.position.values, ds.velocity.values
    speed = np.linalg.norm(velocity, axis=-1)
    vmax = float(np.nanpercentile(speed, 99)) or 1.0
    top = min(height, float(np.nanmax(position[0, :, 2])) + 4 * radius)
    below = 0.25 * top

    fig, ax = plt.subplots(figsize=(4.2, 4.2 * (top + below) / (2 * rc) * 0.85 + 0.6), dpi=dpi)
    ax.set_aspect("equal")
    ax.set_xlim(-1.05 * rc, 1.05 * rc)
    ax.set_ylim(-below, top)
    ax.grid(False)
    ax.set_xlabel("x (m), slice y = 0")
    ax.set_ylabel("z (m)")
    walls, (r_max, _lo, _hi) = walls_of(a)
    for xs, zs in walls.traces((r_max, 0.0, top)):     # each wall's kind draws its own trace
        ax.plot(xs, zs, color="k", lw=2)
    discs = EllipseCollection([], [], [], units="x", offsets=np.empty((0, 2)),
                              offset_transform=ax.transData, cmap="viridis")
    discs.set_clim(0.0, vmax)
    ax.add_collection(discs)
    fig.colorbar(discs, ax=ax, label="speed |v| (m/s)", shrink=0.8)
    title = ax.set_title("")
    speed_note = "" if slowdown < 1.01 else f", {slowdown:.1f}x slowed down"

    def draw(k: int):
        idx, r = slice_of(position[k], radius)
        discs.set_offsets(np.c_[position[k, idx, 0], position[k, idx, 2]])
        discs.set_widths(2 * r)      # full axes in data units (units="x": the x axis)
        discs.set_heights(2 * r)
        discs.set_angles(np.zeros_like(r))
        discs.set_array(speed[k, idx])
        title.set_text(f"D = {orifice * 1e3:.1f} mm, f = {freq:g} Hz\n"
                       f"t = {times[k]:.2f} s{speed_note}")
        return discs, title

    anim = FuncAnimation(fig, draw, frames=len(times), blit=False)
    try:
        with atomic_path(out, suffix=".gif") as tmp:      # (Pillow picks the format by it)
            anim.save(tmp, writer=PillowWriter(fps=fps), dpi=dpi)
    finally:
        plt.close(fig)
    return Path(out)


def movie_page(gif: str | Path, out: str | Path, title: str = "") -> Path:
    """A self-contained HTML page showing the GIF (embedded as a data URI), for the report,
    whose viewer shows PNG/SVG/JPEG and HTML pages but offers GIFs only as downloads."""
    data = base64.b64encode(Path(gif).read_bytes()).decode("ascii")
    title = html.escape(title or Path(gif).stem)
    return write_text(f"<!DOCTYPE html><html><head><meta charset='utf-8'><title>{title}</title>"
                      "</head><body style='margin:0;text-align:center;font-family:sans-serif'>"
                      f"<p>{title}</p><img alt='{title}' src='data:image/gif;base64,{data}'>"
                      "</body></html>", out)
