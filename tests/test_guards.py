"""Guards at the extremes (silostudy.regime): the a-priori impact speed, grains inside walls, the
run-time guard on the impacts a run really has, the regime every output states, and error
messages that name the key first."""
import copy
import json
import math

import numpy as np
import pytest
import xarray as xr
import yaml

from silostudy.cli import main
from silostudy.dem.walls import WallSet
from silostudy.dem.watchdog import SimulationError
from silostudy.material import Material, hertz_collision_time
from silostudy.regime import dt_limits
from silostudy.runner import run_scene
from silostudy.scene import Outputs, Scene, scene_from_dict
from silostudy.stability import collision_probe
from silostudy.validate import ConfigError, read_yaml

R = 2.9e-3


def drop(e=0.05, height=5.0, dt=None):
    """One grain dropped from `height` onto a plate (the case `check` once passed at 0.34 m/s)."""
    v = math.sqrt(2 * 9.81 * height)
    m = Material(5e7, 0.3, e, 0.5, 2655.0)
    if dt is None:
        dt = 0.137 * hertz_collision_time(m, R, v)   # what check accepted before the guards
    return {"material": {"youngs_modulus": 5e7, "poisson_ratio": 0.3, "restitution": e,
                         "friction": 0.5, "density": 2655.0},
            "time_step": dt, "duration": math.sqrt(2 * height / 9.81) + 0.01,
            "neighbour_skin": 0.05,
            "grains": {"radius": R, "positions": [[0.0, 0.0, height + R]]},
            "walls": [{"type": "plane", "point": [0, 0, 0], "normal": [0, 0, 1]}],
            "outputs": {"snapshot_interval": 0.005, "energy_interval": 0.005}}


def test_check_sees_the_fall_and_refuses_the_5m_drop_at_e_005():
    doc = drop()
    with pytest.raises(ConfigError, match=r"key 'time_step'.*at impacts of 9.9\d* m/s"):
        scene_from_dict(doc)
    # setting impact_speed low by hand cannot lower the bound any more
    doc["impact_speed"] = 0.1
    with pytest.raises(ConfigError, match="key 'time_step'"):
        scene_from_dict(doc)


def test_run_stops_the_drop_at_the_dt_check_accepted_before(tmp_path):
    """The same scene built without the check: the guard sees the 9.9 m/s impact coming and
    stops with the cause (exit 3 from the CLI)."""
    doc = drop()
    scene = Scene(material=Material(5e7, 0.3, 0.05, 0.5, 2655.0), radius=R,
                  positions=np.array(doc["grains"]["positions"]), time_step=doc["time_step"],
                  duration=doc["duration"], walls=_plate(), neighbour_skin=0.05,
                  outputs=Outputs(snapshot_interval=0.005, energy_interval=0.005), source=doc)
    with pytest.raises(SimulationError) as err:
        run_scene(scene, tmp_path / "out")
    text = str(err.value)
    assert "impacts at 9.9" in text and "dt / t_c = 0.13" in text
    assert "above the stable 0.08 for e = 0.05" in text
    partial = xr.open_dataset(tmp_path / "out" / "trajectory.nc.partial")
    assert partial.attrs["regime_stability"] == "unstable"


def _plate():
    w = WallSet()
    w.add_plate((0, 0, 0), (0, 0, 1))
    return w


def test_run_warns_between_the_accuracy_and_the_stability_limit(tmp_path, capsys):
    """A 0.5 m drop at e = 0.9 with dt / t_c = 0.3 (accurate up to 0.175, stable 0.4): it runs,
    says so in the log and in its outputs."""
    doc = drop(e=0.9, height=0.5)
    doc["time_step"] = 0.3 * hertz_collision_time(Material(5e7, 0.3, 0.9, 0.5, 2655.0), R,
                                                  math.sqrt(2 * 9.81 * 0.5) + 0.2)
    path = tmp_path / "warn.yaml"
    path.write_text(yaml.safe_dump(doc))
    assert main(["run", str(path), "--out", str(tmp_path / "out")]) == 0
    err = capsys.readouterr().err
    assert "WARNING" in err and "above the accurate 0.175 for e = 0.9" in err
    traj = xr.open_dataset(tmp_path / "out" / "trajectory.nc")
    assert traj.attrs["regime_accuracy"] == "beyond accuracy"
    assert traj.attrs["regime_stability"] == "stable"


@pytest.mark.parametrize("e", [0.05, 0.1, 0.3])
def test_restitution_within_1_percent_just_below_the_accuracy_limit(e):
    _, accurate = dt_limits(e)
    err, _ = collision_probe(e, 0.95 * accurate)
    assert err < 0.01


def test_grain_inside_a_wall_is_refused_naming_grain_and_wall():
    doc = drop(e=0.9, height=0.01)
    doc["grains"]["positions"] = [[0.0, 0.0, 0.05], [0.0, 0.0, 0.5 * R]]
    with pytest.raises(ConfigError) as err:
        scene_from_dict(doc)
    assert str(err.value).startswith("key 'grains.positions': grain 1 starts inside wall 0 (plane)")


def test_packing_keeps_every_grain_inside_the_walls_it_is_given():
    box = [[-0.02, -0.02, 0.0], [0.02, 0.02, 0.03]]
    walls = [{"type": "plane", "point": [0, 0, 0], "normal": [0, 0, 1]},
             {"type": "plane", "point": [0.02, 0, 0], "normal": [-1, 0, 0]},
             {"type": "plane", "point": [-0.02, 0, 0], "normal": [1, 0, 0]}]
    doc = drop(e=0.9, height=0.01)
    doc["grains"] = {"radius": R, "packing": {"count": 120, "box": box, "seed": 3}}
    doc["walls"] = walls
    scene = scene_from_dict(doc)
    p = scene.positions
    assert p[:, 2].min() >= R and p[:, 0].max() <= 0.02 - R and p[:, 0].min() >= -0.02 + R
    eng = scene.engine()
    assert eng.max_overlap() == 0.0
    en = eng.energies()
    assert en["elastic"] == 0.0


def test_regime_attributes_agree_with_an_independent_computation(tmp_path):
    """Two grains head on at 1.2 m/s: the approach speed is the initial one, dt / t_c follows
    from the Hertz time at it, and the largest overlap / d is the largest one in the stored
    trajectory (snapshots at the guard's own interval)."""
    doc = {"material": {"youngs_modulus": 5e7, "poisson_ratio": 0.3, "restitution": 0.9,
                        "friction": 0.5, "density": 2655.0},
           "gravity": [0, 0, 0], "time_step": 2e-6, "duration": 0.0006,
           "grains": {"radius": R, "positions": [[0, 0, 0], [2 * R + 1e-4, 0, 0]],
                      "velocities": [[0.6, 0, 0], [-0.6, 0, 0]]},
           "outputs": {"snapshot_interval": 2e-6, "energy_interval": 2e-6}}
    path = tmp_path / "pair.yaml"
    path.write_text(yaml.safe_dump(doc))
    assert main(["run", str(path), "--out", str(tmp_path / "out")]) == 0
    traj = xr.open_dataset(tmp_path / "out" / "trajectory.nc")
    a = traj.attrs
    assert a["regime_max_approach_speed"] == pytest.approx(1.2, rel=1e-3)
    tc = hertz_collision_time(Material(5e7, 0.3, 0.9, 0.5, 2655.0), R, 1.2)
    assert a["regime_max_dt_over_tc"] == pytest.approx(2e-6 / tc, rel=1e-3)
    gap = np.linalg.norm(traj.position[:, 1] - traj.position[:, 0], axis=1)
    assert a["regime_max_overlap_over_d"] == pytest.approx(float((2 * R - gap).max()) / (2 * R),
                                                           rel=1e-9)
    # and the Hertz theory of the elastic part: delta_max = (15 m* v^2 / (16 Y* sqrt(R*)))^(2/5)
    m = 2655.0 * 4 / 3 * math.pi * R ** 3
    y = 5e7 / (2 * (1 - 0.3 ** 2))
    delta = (15 * (m / 2) * 1.2 ** 2 / (16 * y * math.sqrt(R / 2))) ** 0.4
    assert 0.9 * delta < a["regime_max_overlap_over_d"] * 2 * R < delta
    assert a["regime_accuracy"] == "within accuracy"
    energy = xr.open_dataset(tmp_path / "out" / "energy.nc")
    assert energy.attrs["regime_max_dt_over_tc"] == a["regime_max_dt_over_tc"]


def test_energy_ceiling_applies_in_silostudy_run(tmp_path):
    """A scene whose grains gain energy from nowhere (an e > 1 hidden by a hand-made material is
    not possible, so: dt far beyond stability, built without the check) is stopped by the guard
    or the watchdog, never finishes with exit 0."""
    doc = drop(e=0.9, height=0.02)
    m = Material(5e7, 0.3, 0.9, 0.5, 2655.0)
    scene = Scene(material=m, radius=R, positions=np.array([[0, 0, R * 0.999], [0, 0, 3 * R]]),
                  time_step=0.9 * hertz_collision_time(m, R, 0.1), duration=0.05,
                  walls=_plate(), outputs=Outputs(energy_interval=0.001), source=doc)
    with pytest.raises(SimulationError):
        run_scene(scene, tmp_path / "out")


SCENE = {"material": {"youngs_modulus": 5e7, "poisson_ratio": 0.3, "restitution": 0.9,
                      "friction": 0.5, "density": 2655.0},
         "gravity": [0.0, 0.0, -9.81], "time_step": 1e-6, "duration": 0.001,
         "grains": {"radius": R, "positions": [[0, 0, 0.01], [0.0065, 0, 0.01]]},
         "walls": [{"type": "plane", "point": [0, 0, 0], "normal": [0, 0, 1]},
                   {"type": "cylinder", "point": [0, 0, 0], "axis": [0, 0, 1], "radius": 0.03}]}


def _mutate(doc, path, value):
    doc = copy.deepcopy(doc)
    node = doc
    for k in path[:-1]:
        node = node[k]
    if value is KeyError:
        del node[path[-1]]
    else:
        node[path[-1]] = value
    return doc


SCENE_MUTATIONS = [
    (("material", "youngs_modulus"), "stiff", "material.youngs_modulus"),
    (("material", "youngs_modulus"), -5.0, "material.youngs_modulus"),
    (("material", "poisson_ratio"), 0.5, "material.poisson_ratio"),
    (("material", "restitution"), 0.0, "material.restitution"),
    (("material", "friction"), [0.5], "material.friction"),
    (("material", "density"), KeyError, "material.density"),
    (("material", "hardness"), 3.0, "material.hardness"),
    (("time_step",), 0.0, "time_step"),
    (("time_step",), 1e-3, "time_step"),
    (("time_step",), KeyError, "time_step"),
    (("duration",), -1.0, "duration"),
    (("gravity",), [0, -9.81], "gravity"),
    (("grains", "radius"), 0, "grains.radius"),
    (("grains", "radius"), KeyError, "grains.radius"),
    (("grains", "positions"), [[0, 0, 0.01], [0.001, 0, 0.01]], "grains.positions"),
    (("grains", "positions"), [[0, 0, 0.001], [0.01, 0, 0.01]], "grains.positions"),
    (("grains", "positions"), [[0.029, 0, 0.01]], "grains.positions"),
    (("grains", "velocities"), [[1, 0, 0]], "grains.velocities"),
    (("grains", "shape"), "cube", "grains.shape"),
    (("walls", 0, "type"), "cone", "walls.0.type"),
    (("walls", 1, "radius"), KeyError, "walls.1.radius"),
    (("walls", 0, "normal"), KeyError, "walls.0.normal"),
    (("walls", 0, "colour"), "red", "walls.0.colour"),
    (("outputs",), {"fields": ["pressure"]}, "outputs.fields.0"),
    (("speed",), 3.0, "speed"),
]


@pytest.mark.parametrize("path, value, key", SCENE_MUTATIONS,
                         ids=[".".join(map(str, p)) + f"={v!r}"[:30] for p, v, _ in SCENE_MUTATIONS])
def test_fuzzed_scenes_exit_2_naming_the_key_first(tmp_path, capsys, path, value, key):
    f = tmp_path / "scene.yaml"
    f.write_text(yaml.safe_dump(_mutate(SCENE, path, value)))
    assert main(["check", str(f)]) == 2
    err = capsys.readouterr().err
    assert err.startswith(f"silostudy: error: key '{key}'"), err


STUDY_MUTATIONS = [
    (("grains", "count"), 2.5, "grains.count"),
    (("grains", "count"), 0, "grains.count"),
    (("silo", "radius"), 0.001, "silo.radius"),
    (("silo", "height"), KeyError, "silo.height"),
    (("fill", "seeds"), [], "fill.seeds"),
    (("fill", "colour"), 1, "fill.colour"),
    (("sweep", "diameters"), [0.05], "sweep.diameters"),
    (("sweep", "replicates"), 3, "sweep.replicates"),
    (("discharge", "duration"), "long", "discharge.duration"),
    (("flowrate", "window"), 0.1, "flowrate.window"),
    (("study",), "a b", "study"),
    (("time_step",), 1e-3, "time_step"),
]


@pytest.mark.parametrize("path, value, key", STUDY_MUTATIONS,
                         ids=[".".join(map(str, p)) + f"={v!r}"[:30] for p, v, _ in STUDY_MUTATIONS])
def test_fuzzed_study_configs_exit_2_naming_the_key_first(tmp_path, capsys, path, value, key):
    doc = read_yaml("config/smoke.yaml")
    f = tmp_path / "study.yaml"
    f.write_text(yaml.safe_dump(_mutate(doc, path, value)))
    assert main(["check", str(f)]) == 2
    err = capsys.readouterr().err
    assert err.startswith(f"silostudy: error: key '{key}'"), err


def test_check_prints_the_a_priori_speed_and_its_parts(tmp_path, capsys):
    doc = drop(e=0.9, height=0.2)
    doc["time_step"] = 1e-6
    doc["walls"].append({"type": "cylinder", "point": [0, 0, 0], "axis": [0, 0, 1],
                         "radius": 0.05, "rotation_frequency": 2.0})
    f = tmp_path / "s.yaml"
    f.write_text(yaml.safe_dump(doc))
    assert main(["check", str(f)]) == 0
    out = capsys.readouterr().out
    # free fall from the centre (0.2 m + R) to the plate (2.01 m/s) plus the cylinder's surface
    # speed 2 pi 2 Hz 0.05 m (0.63 m/s)
    expected = math.sqrt(2 * 9.81 * (0.2 + R)) + 2 * math.pi * 2.0 * 0.05
    assert f"impact speed {expected:.3g} m/s" in out


def test_a_grain_gone_to_nan_between_checks_stops_a_scene_run_with_its_partial_output(
        tmp_path, monkeypatch):
    """The list build meets the NaN before the watchdog's next check: the run stops with the
    cause, its trajectory so far kept (as the watchdog's stop keeps it)."""
    from silostudy.dem.engine import Engine
    doc = drop(e=0.9, height=0.05, dt=2e-6)
    doc["grains"]["positions"] = [[0.0, 0.0, 0.05 + R], [0.02, 0.0, 0.05 + R],
                                  [-0.02, 0.0, 0.05 + R]]
    run, calls = Engine.run, []

    def run_then_break(self, nsteps):
        calls.append(nsteps)
        if len(calls) == 3:
            self.g["pos"][0] = np.nan
            self.g["pos"][1, 2] += 2 * self.skin   # (grains 1 and 2 a skin further apart:
        return run(self, nsteps)                    # the list is outdated, it is built next)

    monkeypatch.setattr(Engine, "run", run_then_break)
    with pytest.raises(SimulationError, match="NaN or infinite at a neighbour-list build"):
        run_scene(scene_from_dict(doc), tmp_path / "out")
    partial = xr.open_dataset(tmp_path / "out" / "trajectory.nc.partial")
    assert partial.time.size >= 2
    assert partial.attrs["regime_stability"] == "stable"     # (the regime it had, closed)
