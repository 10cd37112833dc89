"""A figure panel with nothing to draw says why (silostudy.plots)."""
import numpy as np
import pytest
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
        assert clogged.get_title() == "D = 20 mm, f = 0 Hz\n1 fill"
        assert "clogged" in " ".join(t.get_text() for t in clogged.texts)
        assert not clogged.collections and len(flowing.collections) == 1   # only one map
        assert flowing.get_title() == "D = 20 mm, f = 1 Hz\n1 fill"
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


# Figs. 6-10 with several fills (replicates) per f: one row / curve / panel per f, the mean ------

FIELDS = ("volume_fraction", "speed", "velocity_r", "velocity_z", "velocity_theta")


def cg_fields(f: float, seed: int, times=(0.5, 1.0), nz: int = 6, z_max: float = 0.1,
              D: float = 0.036) -> xr.Dataset:
    """A cg_fields-like dataset of one fill: every field linear in r and z (so that a fill
    interpolated onto another's nodes keeps its values exactly), different for each seed."""
    r = np.linspace(0.002, 0.046, 5)
    z = np.linspace(-0.5 * D, z_max, nz)
    t = np.asarray(times, float)
    R, Z = np.meshgrid(r, z, indexing="ij")
    ds = xr.Dataset(coords={"time": t, "r": r, "z": z},
                    attrs={"orifice_diameter": D, "rotation_frequency": f, "seed": seed,
                           "silo_radius": 0.0475, "grain_radius": 2.9e-3})
    for k, name in enumerate(FIELDS):
        ds[name] = (("time", "r", "z"), (1.0 + seed + k) * (1.0 + 10 * R + 3 * Z)[None]
                    * (1.0 + t[:, None, None]) * (0.1 + f))
    return ds


def captured(monkeypatch):
    figures = []
    monkeypatch.setattr(fields, "save", lambda fig, path: figures.append(fig))
    return figures


def grid_axes(fig):
    """The subplot grid's axes (not the colour bar), and the grid's (rows, columns)."""
    axes = [ax for ax in fig.axes if ax.get_subplotspec() is not None]
    return axes, axes[0].get_subplotspec().get_geometry()[:2]


@pytest.mark.parametrize("draw", [fields.fig6_volume_fraction, fields.fig7_velocity,
                                  fields.fig8_azimuthal_velocity])
def test_maps_have_one_row_per_f_not_per_fill(tmp_path, monkeypatch, draw):
    figures = captured(monkeypatch)
    runs = [cg_fields(f, seed) for f in (0.3, 1.0) for seed in (3, 4)]
    draw(runs, tmp_path / "fig")
    (fig,) = figures
    try:
        axes, shape = grid_axes(fig)
        assert shape == (2, 2)                      # 2 f x 2 times, not 4 runs x 2 times
        labels = [ax.get_ylabel() for ax in axes if ax.get_ylabel()]
        assert labels == ["f = 0.3 Hz\nmean of 2 fills\nz / Rc",
                          "f = 1 Hz\nmean of 2 fills\nz / Rc"]
    finally:
        plt.close(fig)


def test_a_map_is_the_mean_of_the_fills_fields(tmp_path, monkeypatch):
    figures = captured(monkeypatch)
    runs = [cg_fields(f, seed) for f in (0.3, 1.0) for seed in (1, 2, 5)]
    fields.fig6_volume_fraction(runs, tmp_path / "fig6")
    (fig,) = figures
    try:
        axes, _ = grid_axes(fig)
        for ax, (f, j) in zip(axes, [(0.3, 0), (0.3, 1), (1.0, 0), (1.0, 1)]):
            mine = [d for d in runs if d.attrs["rotation_frequency"] == f]
            want = np.mean([d.volume_fraction.isel(time=j).values.T for d in mine], axis=0)
            (mesh,) = ax.collections
            np.testing.assert_allclose(np.asarray(mesh.get_array()).reshape(want.shape), want,
                                       rtol=1e-12)
    finally:
        plt.close(fig)


def test_fill_mean_regrids_and_keeps_only_the_times_every_fill_has():
    """Fills of different bed heights (z grids) and map times: the mean on the common nodes at
    the common times, the left-out times recorded."""
    a = cg_fields(0.3, 1, times=(0.5, 1.0, 1.5))
    b = cg_fields(0.3, 2, times=(0.5, 1.0), nz=9, z_max=0.13)
    m = fields.fill_mean([a, b], ["volume_fraction", "velocity_r"])
    assert m.attrs["fills"] == 2 and m.attrs["seeds"] == [1, 2]
    assert m.attrs["dropped_times"] == [1.5] and m.attrs["regridded"] == 1
    np.testing.assert_allclose(m.z, a.z)                       # b covers a's range
    np.testing.assert_allclose(m.time, [0.5, 1.0])
    b_on_a = b.volume_fraction.interp(z=a.z)
    want = 0.5 * (a.volume_fraction.sel(time=[0.5, 1.0]) + b_on_a)
    np.testing.assert_allclose(m.volume_fraction.values, want.values, rtol=1e-12)
    # the fields are linear in z: the interpolation is exact
    np.testing.assert_allclose(b_on_a.values, cg_fields(0.3, 2).volume_fraction.values,
                               rtol=1e-12)


def test_fill_mean_weights_a_velocity_by_the_fills_volume_fraction():
    """A velocity is P / rho of each fill: its mean over fills is sum(phi V) / sum(phi), so a
    fill with no grains at a node (phi = 0, V = 0) leaves the other's velocity there, and a
    fill twice as dense counts twice; where no fill has grains the plain mean (0) stays. The
    volume fraction itself is a plain mean."""
    a, b = cg_fields(0.3, 1), cg_fields(0.3, 2)
    a["volume_fraction"][:] = 0.5
    b["volume_fraction"][:] = 0.25
    b["volume_fraction"][:, 0, 0] = 0.0            # fill 2 empty at the first node
    b["velocity_z"][:, 0, 0] = 0.0
    a["volume_fraction"][:, 1, 1] = 0.0            # no grains at all at another node
    b["volume_fraction"][:, 1, 1] = 0.0
    a["velocity_z"][:, 1, 1] = 0.0
    b["velocity_z"][:, 1, 1] = 0.0
    m = fields.fill_mean([a, b], ["velocity_z", "volume_fraction"])
    assert set(m.data_vars) == {"velocity_z", "volume_fraction"}
    va, vb = a.velocity_z.values, b.velocity_z.values
    want = (0.5 * va + 0.25 * vb) / 0.75
    want[:, 0, 0] = va[:, 0, 0]
    want[:, 1, 1] = 0.0
    np.testing.assert_allclose(m.velocity_z.values, want, rtol=1e-12)
    np.testing.assert_allclose(m.volume_fraction.values[:, 0, 0], 0.25, rtol=1e-12)
    # without the volume fraction among the fills' variables: the plain mean
    plain = fields.fill_mean([a.drop_vars("volume_fraction"), b.drop_vars("volume_fraction")],
                             ["velocity_z"])
    np.testing.assert_allclose(plain.velocity_z.values, 0.5 * (va + vb), rtol=1e-12)


def test_a_map_time_not_in_every_fill_is_left_out_and_the_figure_says_so(tmp_path, monkeypatch):
    figures = captured(monkeypatch)
    runs = [cg_fields(0.3, 1, times=(0.5, 1.0, 1.5)), cg_fields(0.3, 2, times=(0.5, 1.0)),
            cg_fields(1.0, 1, times=(0.5, 1.0, 1.5)), cg_fields(1.0, 2, times=(0.5, 1.0, 1.5))]
    fields.fig7_velocity(runs, tmp_path / "fig7")
    (fig,) = figures
    try:
        axes, shape = grid_axes(fig)
        assert shape == (2, 3)
        assert "f = 0.3 Hz: t = 1.50 s" in fig.get_suptitle()
        missing = axes[2]                            # row f = 0.3 Hz, t = 1.5 s
        assert not missing.collections and "every fill" in missing.texts[0].get_text()
        assert len(axes[5].collections) >= 1         # f = 1 Hz has it
    finally:
        plt.close(fig)


def orifice_profiles(f: float, seed: int, frames: int = 12, D: float = 0.02) -> xr.Dataset:
    ds = orifice_mean(f, frames)
    ds.attrs.update(seed=seed, orifice_diameter=D)
    if frames:
        x = ds.r.values
        for k, name in enumerate(fields.ORIFICE_PROFILES):
            ds[name] = ("r", (1.0 + seed + k) * (1.0 - x) * (0.5 + f))
        ds["kinetic_pressure"] = ds.kinetic_pressure * (1 + seed)
    return ds


def test_fig9_draws_one_curve_per_f_the_mean_of_the_fills(tmp_path, monkeypatch):
    figures = captured(monkeypatch)
    means = [orifice_profiles(f, s) for f in (0.3, 1.0) for s in (1, 2)]
    means.append(orifice_profiles(0.3, 3, frames=0))          # a fill that clogged
    fields.fig9_orifice_profiles(means, tmp_path / "fig9")
    (fig,) = figures
    try:
        phi = fig.axes[0]
        assert len(phi.lines) == 2
        assert [t.get_text() for t in phi.get_legend().get_texts()] == [
            "f = 0.3 Hz, mean of 2 of 3 fills (1 clogged)", "f = 1 Hz, mean of 2 fills"]
        inside = means[0].r.values <= 0.01
        want = 0.5 * (means[0].orifice_volume_fraction + means[1].orifice_volume_fraction)
        np.testing.assert_allclose(phi.lines[0].get_ydata(), want.values[inside])
    finally:
        plt.close(fig)


def test_fig10_has_one_panel_per_f_the_mean_of_the_fills(tmp_path, monkeypatch):
    figures = captured(monkeypatch)
    means = [orifice_profiles(f, s) for f in (0.3, 1.0) for s in (1, 2)]
    fields.fig10_kinetic_pressure_maps({0.02: means}, tmp_path / "fig10")
    (fig,) = figures
    try:
        axes, shape = grid_axes(fig)
        assert shape == (1, 2)
        assert [ax.get_title() for ax in axes] == ["D = 20 mm, f = 0.3 Hz\nmean of 2 fills",
                                                   "D = 20 mm, f = 1 Hz\nmean of 2 fills"]
        (mesh,) = axes[0].collections
        np.testing.assert_allclose(np.asarray(mesh.get_array()), 2.0 * 2.5)   # (2 + 3) / 2 * 2
    finally:
        plt.close(fig)


# Fig. 11: a panel's title says small or large only of sizes that are ----------------------------

def pressure_table(diameters, d=5.8e-3):
    n = len(diameters)
    pk = np.array([[10.0 + i, 11.0 + i, 12.0 + i] for i in range(n)])
    return xr.Dataset({"kinetic_pressure": (("D", "f"), pk),
                       "kinetic_pressure_ci95": (("D", "f"), np.full((n, 3), 1.0))},
                      coords={"D": list(diameters), "f": [0.0, 0.3, 1.0]},
                      attrs={} if d is None else {"grain_diameter": d})


def fig11_titles(monkeypatch, tmp_path, table, **kw):
    figures = captured(monkeypatch)
    fields.fig11_kinetic_pressure_vs_f(table, tmp_path / "fig11", **kw)
    (fig,) = figures
    try:
        return [ax.get_title() for ax in fig.axes[:2]]
    finally:
        plt.close(fig)


def test_fig11_does_not_call_large_orifices_small(tmp_path, monkeypatch):
    """30 and 36 mm with 5.8 mm grains (5.2 d and 6.2 d): both large; panel a is not 'small'."""
    a, b = fig11_titles(monkeypatch, tmp_path, pressure_table([0.030, 0.036]))
    assert "small" not in a and "small" not in b
    assert a == "a) absolute\nlarge orifices (D/d >= 4.8): D = 30 mm (5.17 d)"
    assert b == "b) over the f = 1 Hz value\nlarge orifices (D/d >= 4.8): D = 36 mm (6.21 d)"


def test_fig11_splits_at_the_small_orifices_when_the_study_has_them(tmp_path, monkeypatch):
    a, b = fig11_titles(monkeypatch, tmp_path, pressure_table([0.0145, 0.020, 0.026, 0.036]))
    assert a == "a) absolute\nsmall orifices (D/d < 4): D = 14.5, 20 mm (2.50 to 3.45 d)"
    # 26 mm is 4.48 d: neither small nor large, so panel b names its sizes only
    assert b == "b) over the f = 1 Hz value\nD = 26, 36 mm (4.48 to 6.21 d)"


def test_fig11_without_a_grain_diameter_names_the_sizes_only(tmp_path, monkeypatch):
    a, b = fig11_titles(monkeypatch, tmp_path, pressure_table([0.0145, 0.036], d=None))
    assert (a, b) == ("a) absolute\nD = 14.5 mm", "b) over the f = 1 Hz value\nD = 36 mm")
    a, _ = fig11_titles(monkeypatch, tmp_path, pressure_table([0.030, 0.036], d=None),
                        grain_diameter=5.8e-3)
    assert "large orifices" in a


# the rule's script: the runs it selects, the grain diameter it passes on ------------------------

def test_the_figures_cg_script_averages_the_fills_and_sizes_fig11(tmp_path, monkeypatch):
    import runpy
    import sys
    from pathlib import Path
    from types import SimpleNamespace

    figures = {}
    monkeypatch.setattr(fields, "save", lambda fig, path: figures.setdefault(Path(path).name, fig))
    monkeypatch.setattr(sys, "stderr", sys.stderr)      # the script redirects it to its log
    paths = {"fields": [], "orifice": []}
    for D in (0.030, 0.036):
        for f in (0.3, 1.0):
            for seed in (1, 2):
                name = f"D{D * 1e3:g}_f{f:g}_r{seed}"
                cg_fields(f, seed, D=D).to_netcdf(tmp_path / f"{name}_fields.nc")
                m = orifice_profiles(f, seed, D=D)
                m.attrs["grain_radius"] = 2.9e-3
                m.to_netcdf(tmp_path / f"{name}_orifice.nc")
                paths["fields"].append(str(tmp_path / f"{name}_fields.nc"))
                paths["orifice"].append(str(tmp_path / f"{name}_orifice.nc"))
    pressure_table([0.030, 0.036], d=None).to_netcdf(tmp_path / "kinetic_pressure.nc")
    names = ["fig6_volume_fraction", "fig7_velocity", "fig8_azimuthal_velocity",
             "fig9_orifice_profiles", "fig10_kinetic_pressure_maps", "fig11_kinetic_pressure_vs_f"]
    snakemake = SimpleNamespace(
        input=SimpleNamespace(pressure=str(tmp_path / "kinetic_pressure.nc"), **paths),
        output=SimpleNamespace(**{n: str(tmp_path / f"{n}.png") for n in names}),
        params=SimpleNamespace(options={"map_diameter": 0.036,
                                        "pressure_diameters": [0.030, 0.036]}),
        log=[str(tmp_path / "figures_cg.log")])
    script = Path(__file__).parents[1] / "workflow/scripts/figures_cg.py"
    try:
        runpy.run_path(str(script), init_globals={"snakemake": snakemake})
        sys.stderr.close()
        assert set(figures) == {f"{n}.png" for n in names}
        _, shape = grid_axes(figures["fig6_volume_fraction.png"])
        assert shape == (2, 2)                          # 2 f (2 fills each) x 2 map times
        assert "D = 36 mm" in figures["fig6_volume_fraction.png"].get_suptitle()
        _, shape = grid_axes(figures["fig10_kinetic_pressure_maps.png"])
        assert shape == (2, 2)                          # 2 D x 2 f
        a, b = (ax.get_title() for ax in figures["fig11_kinetic_pressure_vs_f.png"].axes[:2])
        assert "large orifices" in a and "small" not in a    # d from the runs' grain_radius
    finally:
        for fig in figures.values():
            plt.close(fig)
