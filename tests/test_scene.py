"""Scene validation: bad input is refused with the key and the allowed range, before any work."""
import copy
import subprocess
import sys

import pytest
import xarray as xr
import yaml

from silostudy.scene import scene_from_dict
from silostudy.validate import ConfigError

TWO_GRAINS = {
    "material": {"youngs_modulus": 5e7, "poisson_ratio": 0.3, "restitution": 0.9,
                 "friction": 0.5, "density": 2655.0},
    "gravity": [0.0, 0.0, 0.0],
    "time_step": 1e-6,
    "duration": 0.002,
    "grains": {"radius": 0.0029, "positions": [[0, 0, 0], [0.0059, 0, 0]],
               "velocities": [[0.5, 0, 0], [-0.5, 0, 0]]},
    "walls": [{"type": "plane", "point": [0, 0, -0.01], "normal": [0, 0, 1]}],
    "outputs": {"snapshot_interval": 0.0005, "energy_interval": 0.0001},
}


def with_change(path, value):
    doc = copy.deepcopy(TWO_GRAINS)
    node = doc
    for k in path[:-1]:
        node = node[k]
    if value is KeyError:
        del node[path[-1]]
    else:
        node[path[-1]] = value
    return doc


@pytest.mark.parametrize("path, value, words", [
    (("material", "youngs_modulus"), -1.0, ["material.youngs_modulus", "> 0"]),
    (("material", "youngs_modulus"), 0.0, ["material.youngs_modulus", "> 0"]),
    (("material", "restitution"), 1.5, ["material.restitution", "(0, 1]"]),
    (("material", "restitution"), 0.0, ["material.restitution", "(0, 1]"]),
    (("material", "friction"), -0.1, ["material.friction", ">= 0"]),
    (("material", "density"), "heavy", ["material.density", "not of type 'number'"]),
    (("material", "colour"), "red", ["material.colour", "unknown key"]),
    (("time_step",), KeyError, ["time_step", "required"]),
    (("time_step",), 1e-3, ["time_step", "collision time", "at most"]),
    (("grains", "positions"), [[0, 0, 0], [0.004, 0, 0]], ["grains.positions", "overlap"]),
    (("walls",), [{"type": "cone"}], ["walls.0.type"]),
])
def test_bad_scene_names_key_and_range(path, value, words):
    with pytest.raises(ConfigError) as err:
        scene_from_dict(with_change(path, value))
    for w in words:
        assert w in str(err.value)


def test_good_scene_builds():
    scene = scene_from_dict(copy.deepcopy(TWO_GRAINS))
    assert len(scene.positions) == 2
    assert scene.time_step / scene.collision_time() < 0.05


def test_cli_rejects_bad_scene_with_exit_code_2(tmp_path):
    bad = with_change(("material", "restitution"), 2.0)
    path = tmp_path / "bad.yaml"
    path.write_text(yaml.safe_dump(bad))
    res = subprocess.run([sys.executable, "-m", "silostudy.cli", "run", str(path), "--out",
                          str(tmp_path / "out")], capture_output=True, text=True)
    assert res.returncode == 2
    assert "material.restitution" in res.stderr
    assert not (tmp_path / "out").exists()


def test_cli_check_prints_collision_time(tmp_path):
    path = tmp_path / "two.yaml"
    path.write_text(yaml.safe_dump(TWO_GRAINS))
    res = subprocess.run([sys.executable, "-m", "silostudy.cli", "check", str(path)],
                         capture_output=True, text=True)
    assert res.returncode == 0, res.stderr
    assert "Hertz collision time" in res.stdout and "dt / t_collision" in res.stdout


def test_missing_scene_file_is_a_clear_error(tmp_path):
    res = subprocess.run([sys.executable, "-m", "silostudy.cli", "check",
                          str(tmp_path / "nope.yaml")], capture_output=True, text=True)
    assert res.returncode == 2 and "no such file" in res.stderr


def test_run_writes_trajectory_and_energy(tmp_path):
    path = tmp_path / "two.yaml"
    path.write_text(yaml.safe_dump(TWO_GRAINS))
    res = subprocess.run([sys.executable, "-m", "silostudy.cli", "run", str(path), "--out",
                          str(tmp_path / "out")], capture_output=True, text=True)
    assert res.returncode == 0, res.stderr
    traj = xr.open_dataset(tmp_path / "out" / "trajectory.nc")
    assert traj.position.dims == ("time", "grain", "xyz")
    assert traj.sizes["time"] == 5 and traj.sizes["grain"] == 2
    assert traj.position.attrs["units"] == "m"
    energy = xr.open_dataset(tmp_path / "out" / "energy.nc")
    for k in ("kinetic_translational", "kinetic_rotational", "elastic", "dissipated"):
        assert energy[k].attrs["units"] == "J"
    # the grains have collided and separated: e = 0.9 leaves 81% of the kinetic energy
    ke = energy.kinetic_translational.values
    assert ke[-1] / ke[0] == pytest.approx(0.81, rel=0.01)
    assert "scene" in traj.attrs and "silostudy_version" in traj.attrs


def test_run_that_goes_bad_stops_with_the_cause_and_keeps_what_it_had(tmp_path):
    """The declared impact speed passes the time-step check, but the grains are 200 times
    faster: the overlap passes 5% of d, the run stops at once with exit code 3."""
    doc = copy.deepcopy(TWO_GRAINS)
    doc["grains"]["velocities"] = [[10.0, 0, 0], [-10.0, 0, 0]]
    doc["impact_speed"] = 0.1
    doc["time_step"] = 2e-5
    doc["outputs"] = {"snapshot_interval": 2e-5, "energy_interval": 2e-5}
    path = tmp_path / "fast.yaml"
    path.write_text(yaml.safe_dump(doc))
    res = subprocess.run([sys.executable, "-m", "silostudy.cli", "run", str(path), "--out",
                          str(tmp_path / "out")], capture_output=True, text=True)
    assert res.returncode == 3, res.stderr
    assert "overlap" in res.stderr and "time step" in res.stderr
    assert (tmp_path / "out" / "trajectory.nc.partial").exists()
    assert not (tmp_path / "out" / "trajectory.nc").exists()
