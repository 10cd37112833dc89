"""The trade study's rungs and table (the runs themselves are `snakemake tradeoff`)."""
import numpy as np
import pytest
import xarray as xr
import yaml
from pathlib import Path

from silostudy.silo.config import study_from_dict
from silostudy.tradeoff import rung_doc, tradeoff_table

BASE = yaml.safe_load((Path(__file__).parents[1] / "config" / "tradeoff.yaml").read_text())["base"]


def test_stiffness_rung_keeps_the_time_step_fraction():
    base = study_from_dict(dict(BASE))
    stiff = study_from_dict(rung_doc(BASE, "youngs_modulus", 1e9))
    assert stiff.material.youngs_modulus == 1e9
    ratio = lambda s: s.time_step / s.collision_time()
    assert ratio(stiff) == pytest.approx(ratio(base), rel=1e-9)
    assert stiff.time_step < base.time_step / 5


def test_size_rung_scales_radius_count_and_height():
    big = study_from_dict(rung_doc(BASE, "size", 16.4))
    base = study_from_dict(dict(BASE))
    scale = 16.4 * base.diameter / base.silo_radius
    assert big.silo_radius / big.diameter == pytest.approx(16.4)
    assert big.count == round(base.count * scale ** 3)
    assert big.silo_height == pytest.approx(base.silo_height * scale)


def test_dt_rung_sets_the_fraction():
    s = study_from_dict(rung_doc(BASE, "dt_fraction", 0.1))
    assert s.time_step / s.collision_time() == pytest.approx(0.1)


def entry(lever, value, q, case="c"):
    r = np.linspace(0, 0.01, 5)
    orifice = xr.Dataset({"orifice_volume_fraction": ("r", np.full(5, 0.5 + 0.1 * (q - 1))),
                          "orifice_velocity_z": ("r", -np.full(5, q))}, coords={"r": r},
                         attrs={"orifice_diameter": 0.02})
    dis = xr.Dataset(attrs={"particle_steps": 1e6 * value, "max_overlap": 1e-5,
                            "grain_diameter": 5.8e-3})
    return {"lever": lever, "value": value, "case": case, "discharge": dis,
            "flow": {"Q": q, "Q_ci95": 0.01}, "orifice": orifice,
            "pressure": xr.Dataset({"kinetic_pressure": ((), 10.0 * q)}), "wall_time": value,
            "dt_over_tc": 0.04}


def test_table_errors_are_relative_to_the_reference_rung():
    levers = {"size": {"rungs": [3.0, 6.0], "reference": 6.0}}
    table = tradeoff_table([entry("size", 3.0, 1.1), entry("size", 6.0, 1.0)], levers)
    small = table.sel(rung="size=3", case="c")
    assert float(small.Q_error) == pytest.approx(0.1)
    assert float(small.kinetic_pressure_error) == pytest.approx(0.1)
    assert float(small.vz_profile_error) == pytest.approx(0.1)
    assert float(table.sel(rung="size=6", case="c").Q_error) == 0.0
