"""The benchmark scenes (silostudy.bench): what `silostudy bench` and benchmarks/ time."""
import math

import numpy as np
import pytest

from silostudy.bench import (DISCHARGE_FREQUENCY, DISCHARGE_ORIFICE, bench_bed, bench_engine,
                             bench_study, run_bench)
from silostudy.dem.walls import CYLINDER, PLATE
from silostudy.silo.config import study_from_dict


@pytest.fixture(scope="module")
def small_bed(tmp_path_factory):
    study = study_from_dict(bench_study(150))
    path = tmp_path_factory.mktemp("bed") / "fill.nc"
    return study, path, bench_bed(study, path)


def test_bench_bed_is_filled_once_then_read(small_bed):
    study, path, bed = small_bed
    assert path.exists() and bed.position.shape == (150, 3)
    again = bench_bed(study, path)
    np.testing.assert_array_equal(again.position.values, bed.position.values)


def test_the_discharge_scene_opens_the_orifice_and_turns_the_bottom(small_bed):
    study, _, bed = small_bed
    settled = bench_engine(study, bed)
    discharge = bench_engine(study, bed, "discharge")
    w0, w1 = settled.w, discharge.w
    bottom = int(np.flatnonzero(w1.kind == PLATE)[0])
    assert np.all(w0.omega == 0.0)
    assert w1.omega[bottom] == pytest.approx(2 * math.pi * DISCHARGE_FREQUENCY)
    assert w1.params[bottom, 0] == pytest.approx(DISCHARGE_ORIFICE / 2)      # the hole's radius
    assert np.any(w1.kind == CYLINDER)
    n0 = discharge.n
    discharge.run(15000)        # 0.15 s: grains fall through the hole, 3 d down into the sink
    assert discharge.n < n0
    settled.run(200)
    assert settled.n == n0


def test_a_bad_scene_is_refused_before_the_fill():
    with pytest.raises(ValueError, match="scene: 'draining' is not one of settled, discharge"):
        run_bench(4000, 10, 1, "draining")
