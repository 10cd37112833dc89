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


def test_fig11_names_the_frequencies_without_a_kinetic_pressure(tmp_path, monkeypatch):
    """A (D, f) without a flowing run has no <p_k>; its curve's legend says at which f."""
    figures = []
    monkeypatch.setattr(fields, "save", lambda fig, path: figures.append(fig))
    pk = np.array([[np.nan, 5.0, 7.0], [20.0, 19.0, 21.0]])
    table = xr.Dataset({"kinetic_pressure": (("D", "f"), pk),
                        "kinetic_pressure_ci95": (("D", "f"), np.full((2, 3), 1.0))},
                       coords={"D": [0.0145, 0.036], "f": [0.0, 0.3, 1.0]})
    fields.fig11_kinetic_pressure_vs_f(table, tmp_path / "fig11")
    (fig,) = figures
    try:
        small, large = (ax.get_legend().get_texts() for ax in fig.axes[:2])
        assert [t.get_text() for t in small] == ["D = 14.5 mm\n(f = 0 Hz: no flowing run)"]
        assert [t.get_text() for t in large] == ["D = 36 mm"]
    finally:
        plt.close(fig)
