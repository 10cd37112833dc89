"""A figure panel with nothing to draw says why (silostudy.plots)."""
import numpy as np
import xarray as xr

from silostudy.plots import fields
from silostudy.plots.style import plt


def orifice_mean(f: float, frames: int) -> xr.Dataset:
    """A cg_orifice-like dataset; without frames while flowing it holds no kinetic pressure."""
    ds = xr.Dataset(coords={"r": np.linspace(0.001, 0.047, 4), "z": np.linspace(-0.01, 0.1, 5)},
                    attrs={"orifice_diameter": 0.02, "rotation_frequency": f,
                           "silo_radius": 0.0475, "frames": frames})
    if frames:
        ds["kinetic_pressure"] = (("r", "z"), np.full((4, 5), 2.0))
    return ds


def test_fig10_says_which_run_clogged_where_its_map_would_be(tmp_path, monkeypatch):
    figures = []
    monkeypatch.setattr(fields, "save", lambda fig, path: figures.append(fig))
    fields.fig10_kinetic_pressure_maps({0.02: [orifice_mean(1.0, 12), orifice_mean(0.0, 0)]},
                                       tmp_path / "fig10")
    (fig,) = figures
    try:
        clogged, flowing = fig.axes[0], fig.axes[1]       # sorted by f
        assert clogged.get_title() == "D = 20 mm, f = 0 Hz"
        assert "clogged" in " ".join(t.get_text() for t in clogged.texts)
        assert not clogged.collections and len(flowing.collections) == 1   # only one map
        assert flowing.get_title() == "D = 20 mm, f = 1 Hz"
    finally:
        plt.close(fig)
