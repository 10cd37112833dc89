"""The speed-accuracy trade study: rung configs, and the error-versus-cost table.

A rung moves one lever from the base config: the stiffness (Y, with dt scaled to keep the base
dt / t_collision), the time step (dt / t_collision), the system size (Rc / d, with N scaled as
(Rc / d)^3 and the silo height with Rc so the bed keeps its shape), or the coarse-graining width
(fields only: those rungs reuse the base simulation). `tradeoff_table` compares each rung with the
lever's reference rung: flow rate Q, the orifice profiles <phi(r)> and <V_z(r)> (RMS difference on
r / R, relative to the reference's mean), <p_k>, and the largest overlap / d, next to the cost
(wall time from the rule's benchmark file, particle-steps).
"""
from __future__ import annotations

import copy
import math

import numpy as np
import xarray as xr

from .material import hertz_collision_time
from .scene import material_from
from .silo.config import study_from_dict


def rung_name(lever: str, value: float) -> str:
    return f"{lever}-{value:g}"


def rung_doc(base: dict, lever: str, value: float) -> dict:
    """The study config of one rung (the base itself for cg_width rungs)."""
    doc = copy.deepcopy(base)
    study = study_from_dict(copy.deepcopy(base))
    ratio = study.time_step / study.collision_time()
    if lever == "youngs_modulus":
        doc["material"]["youngs_modulus"] = float(value)
        stiff = material_from(doc["material"])
        doc["time_step"] = float(ratio * hertz_collision_time(stiff, study.radius,
                                                              study.impact_speed()))
    elif lever == "dt_fraction":
        doc["time_step"] = float(value * study.collision_time())
    elif lever == "size":
        d = study.diameter
        scale = value * d / study.silo_radius
        doc["silo"]["radius"] = float(value * d)
        doc["silo"]["height"] = float(study.silo_height * scale)
        doc["grains"]["count"] = int(round(study.count * scale ** 3))
    elif lever != "cg_width":
        raise ValueError(f"unknown lever {lever}")
    name = rung_name(lever, value) if lever != "cg_width" else "base"
    doc["study"] = "tradeoff-" + "".join(ch if ch.isalnum() or ch in "-_" else "_" for ch in name)
    return doc


def simulation_of(lever: str, value: float) -> str:
    """The folder name of the simulation a rung uses (cg_width rungs share the base one)."""
    return "base" if lever == "cg_width" else rung_name(lever, value)


def _profile_error(run: xr.Dataset, ref: xr.Dataset, name: str) -> float:
    """RMS difference of an orifice profile on r / R in [0, 0.9], over the reference's mean."""
    x = np.linspace(0.0, 0.9, 10)
    a = np.interp(x, run.r.values / (0.5 * run.attrs["orifice_diameter"]), run[name].values)
    b = np.interp(x, ref.r.values / (0.5 * ref.attrs["orifice_diameter"]), ref[name].values)
    scale = np.mean(np.abs(b))
    return float(np.sqrt(np.mean((a - b) ** 2)) / scale) if scale > 0 else np.nan


def tradeoff_table(entries: list[dict], levers: dict) -> xr.Dataset:
    """entries: {lever, value, case, flow (dict Q, Q_ci95), orifice (Dataset), pressure (Dataset),
    discharge (Dataset), wall_time (s)} -> tradeoff.nc (dims lever_rung, case)."""
    cases = sorted({e["case"] for e in entries})
    rungs = [(lv, float(v)) for lv, spec in levers.items() for v in spec["rungs"]]
    shape = (len(rungs), len(cases))
    names = ("wall_time", "particle_steps", "Q", "Q_ci95", "Q_error", "Q_error_ci95",
             "phi_profile_error", "vz_profile_error", "kinetic_pressure", "kinetic_pressure_error",
             "max_overlap_over_d", "dt_over_tc")
    out = {k: np.full(shape, np.nan) for k in names}
    index = {(e["lever"], float(e["value"]), e["case"]): e for e in entries}
    for i, (lever, value) in enumerate(rungs):
        ref_value = float(levers[lever]["reference"])
        for j, case in enumerate(cases):
            e = index.get((lever, value, case))
            ref = index.get((lever, ref_value, case))
            if e is None:
                continue
            dis = e["discharge"]
            out["wall_time"][i, j] = e["wall_time"]
            out["particle_steps"][i, j] = float(dis.attrs["particle_steps"])
            out["Q"][i, j] = e["flow"]["Q"]
            out["Q_ci95"][i, j] = e["flow"]["Q_ci95"]
            out["max_overlap_over_d"][i, j] = float(dis.attrs["max_overlap"]) / float(
                dis.attrs["grain_diameter"])
            out["dt_over_tc"][i, j] = e["dt_over_tc"]
            out["kinetic_pressure"][i, j] = float(e["pressure"].kinetic_pressure)
            if ref is None:
                continue
            q_ref = ref["flow"]["Q"]
            out["Q_error"][i, j] = (e["flow"]["Q"] - q_ref) / q_ref
            out["Q_error_ci95"][i, j] = math.hypot(e["flow"]["Q_ci95"], ref["flow"]["Q_ci95"]) / q_ref
            if "orifice_volume_fraction" in e["orifice"] and "orifice_volume_fraction" in ref["orifice"]:
                out["phi_profile_error"][i, j] = _profile_error(e["orifice"], ref["orifice"],
                                                                "orifice_volume_fraction")
                out["vz_profile_error"][i, j] = _profile_error(e["orifice"], ref["orifice"],
                                                               "orifice_velocity_z")
            pk_ref = float(ref["pressure"].kinetic_pressure)
            out["kinetic_pressure_error"][i, j] = (out["kinetic_pressure"][i, j] - pk_ref) / pk_ref
    units = {"wall_time": "s", "particle_steps": "1", "Q": "kg s-1", "Q_ci95": "kg s-1",
             "kinetic_pressure": "Pa"}
    ds = xr.Dataset({k: (("rung", "case"), v, {"units": units.get(k, "1")}) for k, v in out.items()},
                    coords={"rung": [f"{lv}={v:g}" for lv, v in rungs],
                            "lever": ("rung", [lv for lv, _ in rungs]),
                            "value": ("rung", [v for _, v in rungs]),
                            "reference": ("rung", [v == float(levers[lv]["reference"])
                                                   for lv, v in rungs]),
                            "case": cases})
    ds.attrs["errors"] = "relative to the lever's reference rung, same case"
    return ds
