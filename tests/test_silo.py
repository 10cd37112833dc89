"""The silo protocol: fill quality, discharge bookkeeping, clogs, rotation, kill-and-resume."""
import copy
import math
import os
import signal
import subprocess
import sys
import time

import numpy as np
import pytest
import xarray as xr
import yaml
from scipy.spatial import cKDTree

from silostudy.silo.config import study_from_dict
from silostudy.silo.protocol import discharge, fill
from silostudy.validate import ConfigError

D = 5.8e-3
TINY = {
    "study": "tiny",
    "material": {"youngs_modulus": 1e7, "poisson_ratio": 0.3, "restitution": 0.9,
                 "friction": 0.5, "density": 2655.0},
    "grains": {"diameter": D, "count": 600},
    "silo": {"radius": 0.025, "height": 0.2},
    "time_step": 2e-5,
    "fill": {"seeds": [1, 2], "max_time": 2.0},
    "discharge": {"duration": 0.6, "clog_time": 0.1},
    "sweep": {"diameters": [0.03], "frequencies": [0.0, 1.0]},
}


def study(**changes):
    doc = copy.deepcopy(TINY)
    for key, value in changes.items():
        section, _, field = key.partition("__")
        if field:
            doc[section][field] = value
        else:
            doc[section] = value
    return study_from_dict(doc)


@pytest.fixture(scope="module")
def filled(tmp_path_factory):
    s = study()
    path = tmp_path_factory.mktemp("fill") / "fill.nc"
    fill(s, 1, path, log=open(os.devnull, "w"))
    return s, path


def test_fill_places_settles_and_packs(filled):
    s, path = filled
    ds = xr.open_dataset(path)
    pos = ds.position.values
    assert pos.shape == (s.count, 3)
    r = s.radius
    # inside the silo (a grain may press into the wall by its overlap only)
    assert np.all(np.hypot(pos[:, 0], pos[:, 1]) <= s.silo_radius - r + 0.01 * D)
    assert np.all(pos[:, 2] >= r - 0.01 * D)
    # no grain-grain overlap above 1% of d
    pairs = cKDTree(pos).query_pairs(2 * r - 0.01 * D)
    assert not pairs
    # settled
    v = ds.velocity.values
    ke = 0.5 * s.grain_mass * np.sum(v ** 2) / s.count
    assert ke < s.settle_kinetic_energy
    # packing fraction of the bulk (away from bottom, wall and free surface), by Monte Carlo
    top = np.quantile(pos[:, 2], 0.9)
    rng = np.random.default_rng(0)
    pts = np.c_[rng.uniform(-1, 1, (40000, 2)) * (s.silo_radius - 2 * D),
                rng.uniform(2 * D, top - 2 * D, 40000)]
    pts = pts[np.hypot(pts[:, 0], pts[:, 1]) < s.silo_radius - 2 * D]
    dist, _ = cKDTree(pos).query(pts)
    phi = float(np.mean(dist < r))
    assert 0.55 <= phi <= 0.64


def test_fill_that_cannot_place_the_grains_is_a_clear_error(tmp_path):
    with pytest.raises(ConfigError, match="grains.count"):
        fill(study(grains={"diameter": D, "count": 20000}), 1, tmp_path / "f.nc",
             log=open(os.devnull, "w"))


def test_discharge_through_large_orifice_conserves_mass(filled, tmp_path):
    s, path = filled
    s = study(discharge={"duration": 3.0, "clog_time": 0.2})
    # an orifice so wide that no grain can rest on the annulus around it: the silo empties
    ds = discharge(s, path, 2 * s.silo_radius - 0.1 * D, 0.0, tmp_path, log=open(os.devnull, "w"))
    m = ds.discharged_mass.values
    assert np.all(np.diff(m) >= 0)
    assert ds.attrs["status"] == "emptied"
    total = ds.attrs["total_mass"]
    assert m[-1] == pytest.approx(total, rel=1e-12)
    in_silo = ds.grains_in_silo.values
    assert np.allclose(in_silo * s.grain_mass + m, total, rtol=1e-12)
    assert ds.discharged_mass.attrs["units"] == "kg"
    assert ds.attrs["orifice_diameter"] == 2 * s.silo_radius - 0.1 * D
    assert ds.attrs["rotation_frequency"] == 0.0
    on_disk = xr.open_dataset(tmp_path / "discharge.nc")
    assert np.array_equal(on_disk.discharged_mass.values, m)


def test_orifice_smaller_than_a_grain_clogs_at_rest(filled, tmp_path):
    s, path = filled
    ds = discharge(s, path, 0.8 * D, 0.0, tmp_path, log=open(os.devnull, "w"))
    assert ds.attrs["status"] == "clogged"
    assert ds.discharged_mass.values[-1] == 0.0
    assert ds.sizes["clog"] == 1 and np.isnan(ds.clog_end.values[0])


def test_rotating_bottom_drags_grains_in_the_rotation_sense(filled, tmp_path):
    s, path = filled
    s = study(discharge={"duration": 0.3, "clog_time": 1.0,
                         "snapshots": {"interval": 0.3}})
    discharge(s, path, 0.8 * D, 1.0, tmp_path, log=open(os.devnull, "w"))
    snap = xr.open_dataset(tmp_path / "snapshots.nc").isel(time=-1)
    pos, vel = snap.position.values, snap.velocity.values
    rho = np.hypot(pos[:, 0], pos[:, 1])
    v_theta = (pos[:, 0] * vel[:, 1] - pos[:, 1] * vel[:, 0]) / rho
    bottom = (pos[:, 2] < 1.2 * s.radius) & (rho > 2 * D)
    assert bottom.sum() > 20
    ratio = v_theta[bottom] / (2 * math.pi * 1.0 * rho[bottom])
    # dragged forward, but slower than the plate (they slide and roll on it)
    assert 0.05 < np.median(ratio) < 1.0


def test_fill_of_other_physics_is_refused(filled, tmp_path):
    _, path = filled
    other = study(material={**TINY["material"], "friction": 0.3})
    with pytest.raises(ConfigError, match="other physics"):
        discharge(other, path, 0.03, 0.0, tmp_path, log=open(os.devnull, "w"))


def test_bad_diameter_is_refused_before_work(filled, tmp_path):
    s, path = filled
    with pytest.raises(ConfigError, match="diameter"):
        discharge(s, path, -0.01, 0.0, tmp_path, log=open(os.devnull, "w"))


def test_kill_and_resume_is_bit_identical(filled, tmp_path):
    """SIGKILL a discharge after it has checkpointed, rerun the same command: same discharge.nc."""
    s, path = filled
    doc = copy.deepcopy(TINY)
    doc["discharge"] = {"duration": 1.5, "clog_time": 0.2, "snapshots": {"interval": 0.25}}
    cfg = tmp_path / "study.yaml"
    cfg.write_text(yaml.safe_dump(doc))
    cmd = [sys.executable, "-m", "silostudy.cli", "discharge", str(cfg), "--fill", str(path),
           "--diameter", "0.02", "--frequency", "0.5", "--checkpoint-every", "0.3"]
    ref = tmp_path / "ref"
    subprocess.run(cmd + ["--out", str(ref)], check=True, capture_output=True)
    killed = tmp_path / "killed"
    proc = subprocess.Popen(cmd + ["--out", str(killed)], stdout=subprocess.DEVNULL,
                            stderr=subprocess.DEVNULL)
    ckpt = killed / "checkpoint.npz"
    deadline = time.time() + 120
    while not ckpt.exists() and proc.poll() is None and time.time() < deadline:
        time.sleep(0.05)
    time.sleep(0.4)
    assert proc.poll() is None, "the run finished before it could be killed"
    proc.send_signal(signal.SIGKILL)
    proc.wait()
    assert ckpt.exists() and not (killed / "discharge.nc").exists()
    res = subprocess.run(cmd + ["--out", str(killed)], check=True, capture_output=True, text=True)
    assert "resumed" in res.stderr
    a = xr.open_dataset(ref / "discharge.nc")
    b = xr.open_dataset(killed / "discharge.nc")
    for v in a.variables:
        assert np.array_equal(a[v].values, b[v].values, equal_nan=True), v
    assert a.attrs == b.attrs
    sa = xr.open_dataset(ref / "snapshots.nc")
    sb = xr.open_dataset(killed / "snapshots.nc")
    assert np.array_equal(sa.position.values, sb.position.values, equal_nan=True)
    assert not ckpt.exists()


def test_corrupt_checkpoint_is_refused(filled, tmp_path):
    s, path = filled
    (tmp_path / "checkpoint.npz").write_bytes(b"0" * 64 + b"\nnot a checkpoint")
    with pytest.raises(ConfigError, match="corrupt"):
        discharge(s, path, 0.03, 0.0, tmp_path, log=open(os.devnull, "w"))


@pytest.mark.parametrize("diameter, frequency", [(D, 5.0), (0.025, 5.0), (0.025, 0.0),
                                                  (0.0125, 1.0)],
                         ids=["D=d,f=5Hz", "D=Rc,f=5Hz", "D=Rc,f=0", "D=Rc/2,f=1Hz"])
def test_discharge_extremes_stay_sane(filled, tmp_path, diameter, frequency):
    _, path = filled
    s = study(discharge={"duration": 0.3, "clog_time": 1.0})
    ds = discharge(s, path, diameter, frequency, tmp_path, log=open(os.devnull, "w"))
    assert ds.attrs["status"] in ("finished", "emptied")
    # overlaps stay below a Hertz impact at the fastest speed the scene can produce (free fall
    # through the orifice region plus the bottom's rim speed): soft grains, no blow-up
    v = math.sqrt(2 * 9.81 * 0.05) + 2 * math.pi * frequency * s.silo_radius
    m_eff, r_eff = s.grain_mass / 2, s.radius / 2
    y_eff = s.material.effective_youngs_modulus
    hertz = (15 * m_eff * v ** 2 / (16 * y_eff * math.sqrt(r_eff))) ** 0.4
    assert ds.attrs["max_overlap"] < hertz
    m = ds.discharged_mass.values
    assert np.all(np.diff(m) >= 0)
    assert np.allclose(ds.grains_in_silo.values * s.grain_mass + m, ds.attrs["total_mass"],
                       rtol=1e-12)


def test_fill_at_the_silos_capacity(tmp_path):
    from silostudy.silo.geometry import lattice_capacity
    n = lattice_capacity(D / 2, 0.02, 0.05)
    s = study(grains={"diameter": D, "count": n}, silo={"radius": 0.02, "height": 0.05})
    ds = fill(s, 1, tmp_path / "fill.nc", log=open(os.devnull, "w"))
    assert ds.sizes["grain"] == n and ds.attrs["max_overlap"] < 0.01 * D
    with pytest.raises(ConfigError, match="at most"):
        fill(study(grains={"diameter": D, "count": n + 1}, silo={"radius": 0.02, "height": 0.05}),
             1, tmp_path / "f2.nc", log=open(os.devnull, "w"))


def test_a_grain_gone_to_nan_between_checks_fails_the_discharge_with_its_partial_record(
        filled, tmp_path, monkeypatch):
    # the list build meets the NaN first (before the watchdog's next check): the run stops as
    # the watchdog's would, with discharge.failed.nc holding what it had and the cause
    from silostudy.dem.engine import Engine
    from silostudy.dem.watchdog import SimulationError
    s, path = filled
    run, calls = Engine.run, []

    def run_then_break(self, nsteps):
        calls.append(nsteps)
        if len(calls) == 3:
            self.g["pos"][0] = np.nan
            self.g["pos"][1, 2] += self.skin     # (the list is outdated: it is built next)
        return run(self, nsteps)

    monkeypatch.setattr(Engine, "run", run_then_break)
    with pytest.raises(SimulationError, match="NaN or infinite at a neighbour-list build"):
        discharge(s, path, 0.03, 0.0, tmp_path, log=open(os.devnull, "w"))
    failed = xr.open_dataset(tmp_path / "discharge.failed.nc")
    assert "NaN or infinite at a neighbour-list build" in failed.attrs["failure"]
    assert failed.attrs["status"] == "failed" and failed.time.size >= 2
    assert not (tmp_path / "discharge.nc").exists()
