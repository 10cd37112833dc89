"""Verdicts of the findings table on synthetic studies with a known answer (silostudy.synthetic
records through the real reducers: flowrate -> fits -> findings)."""
import numpy as np
import pytest

from silostudy.reduce.fits import eq1, fits_table
from silostudy.reduce.findings import CONTRADICTED, REPRODUCED, UNRESOLVED, findings_table
from silostudy.reduce.flowrate import flowrate_table
from silostudy.reduce.intervals import FlowingRule, clopper_pearson
from silostudy.synthetic import synthetic_discharge

d = 5.8e-3
SIZES = [2.07 * d, 2.5 * d, 2.9 * d, 3.45 * d, 6.2 * d, 7.9 * d]
FREQS = [0.0, 0.3, 1.0]
RULE = FlowingRule(skip=0.2, max_fraction=0.9)


def study(fills, dip=0.0, small_rise=0.2, noise=0.3, alpha1=(9.0, 4.0), spread=0.01, freqs=FREQS,
          grain_mass=2.7e-4):
    """Runs of a synthetic study: Eq. (1) with alpha2 = 4 mm and alpha1 falling linearly in f
    (Dmin = 1.52 d at f = 0 as in the paper, 0.96 d at 1 Hz), orifices below 4.8 d clogged at
    f = 0 and `small_rise` slower at 0.3 Hz than Eq. (1) says, large ones `dip` slower at 0.3 Hz
    than at 0 and 1 Hz."""
    runs = []
    for D in SIZES:
        for f in freqs:
            a1 = alpha1[0] + (alpha1[1] - alpha1[0]) * f
            q = eq1(D, 1900.0, a1, 4e-3)
            if D < 4.8 * d:
                q = 1e-9 if f == 0.0 else q * (1 - small_rise * (f == 0.3))
            else:
                q *= 1 - dip * (f == 0.3)
            for s in range(fills):
                runs.append(synthetic_discharge(
                    q, 2.0, seed=s, run_seed=1000 * s + 10 * SIZES.index(D) + freqs.index(f),
                    orifice_diameter=D, rotation_frequency=f, n_grains=10 ** 6,
                    correlation_time=0.005, amplitude=noise, fill_spread=spread, clog_time=0.3,
                    grain_mass=grain_mass))
    return runs


def verdicts(runs):
    flow = flowrate_table(runs, RULE)
    table = findings_table(flow, fits_table(flow, draws=200))
    return {int(c): str(v) for c, v in zip(table.claim.values, table.verdict.values)}, table


def test_a_study_with_the_papers_effects_reproduces_claims_1_2_3():
    v, table = verdicts(study(10, dip=0.05, noise=0.15))
    assert v[1] == REPRODUCED and v[2] == REPRODUCED and v[3] == REPRODUCED, table.detail.values
    # 3.45 d clogs for good at f = 0: no Q(0), so claim 3 is judged at 6.2 d and 7.9 d
    assert "3.45 d" not in str(table.detail.values[2])
    assert v[6] == v[7] == v[8] == UNRESOLVED     # no snapshot runs


def test_a_dmin_that_falls_with_f_reproduces_claim_5():
    """Eq. (1) exactly, with Dmin = 1.52 d at f = 0 falling by 0.62 d/Hz: the bootstrap over 6
    fills resolves the slope's sign and its Dmin(0) interval holds the true value. The grains
    are 100 times lighter than the default's (2.7e-6 kg): with 2.7e-4 kg a 2 s run at 2.07 d
    counts ~150 grains, ~8% of counting noise a run, against Eq. (1)'s 20% below D^2.5 there at
    1 Hz, which leaves Dmin(1 Hz) and so the slope unresolved once the intervals have their
    small-sample t scaling (with 10 fills too: -0.64 d/Hz [-1.65, +0.05])."""
    v, table = verdicts(study(6, small_rise=0.0, grain_mass=2.7e-6))
    assert v[5] == REPRODUCED, str(table.detail.values[4])
    assert "contains the paper's 1.52 d" in str(table.detail.values[4])


def test_a_flat_large_orifice_and_a_weak_rise_contradict_claims_2_and_3():
    v, table = verdicts(study(8, dip=0.0, small_rise=-0.1, alpha1=(4.0, 4.0)))
    assert v[2] == CONTRADICTED and v[3] == CONTRADICTED, table.detail.values


def test_noise_larger_than_the_effect_leaves_the_claims_unresolved():
    v, table = verdicts(study(3, dip=0.05, noise=3.0, spread=0.08))
    assert v[3] == UNRESOLVED, table.detail.values[2]
    # three fills all clogged: Clopper-Pearson [0.29, 1] does not exclude 1/2
    assert v[1] == UNRESOLVED


def test_the_table_gives_each_claims_own_interval_not_one_made_symmetric():
    """Clopper-Pearson's interval of 6 of 6 fills clogged is [0.54, 1] and a bootstrap's
    t-scaled percentiles need not lie evenly about the value: ci95_low and ci95_high are those
    bounds (the table once gave value +- the larger distance, a clogged fraction up to 1.71;
    6 fills: fewer give no fit interval, intervals.MIN_BOOTSTRAP_FILLS)."""
    flow = flowrate_table(study(6, dip=0.05, noise=3.0, spread=0.08), RULE)
    fits = fits_table(flow, draws=200)
    table = findings_table(flow, fits).set_index(claim="claim")
    one = table.sel(claim=1)
    assert float(one.value) == 1.0
    assert (float(one.ci95_low), float(one.ci95_high)) == pytest.approx(clopper_pearson(6, 6))
    for claim, name in ((4, "C_ratio"), (5, "Dmin_slope")):
        row = table.sel(claim=claim)
        bounds = tuple(float(b) for b in fits[f"{name}_interval"].values)
        assert np.all(np.isfinite(bounds)), claim
        assert (float(row.ci95_low), float(row.ci95_high)) == pytest.approx(bounds), claim
        assert bounds[0] <= float(row.value) <= bounds[1]


def test_fewer_than_six_fills_give_the_fit_claims_no_interval():
    """Claims 4 and 5 rest on the Eq. (1) fits' bootstrap, whose intervals under-cover with 3 and
    4 fills (benchmarks/fit_coverage.json): 5 fills give them no interval and no verdict, even
    for the strong Dmin fall claim 5's test resolves with 6."""
    v, table = verdicts(study(5, small_rise=0.0, grain_mass=2.7e-6))
    t = table.set_index(claim="claim")
    for claim in (4, 5):
        assert v[claim] == UNRESOLVED
        assert np.isnan(float(t.sel(claim=claim).ci95_low)), claim


def test_one_fill_never_decides_a_verdict():
    v, table = verdicts(study(1, dip=0.05))
    assert set(v.values()) == {UNRESOLVED}
    assert "one fill" in str(table.detail.values[2])


def orifice_fields(fills, phi_dip=0.0, vz_dip=0.0, noise=0.003, seed=3):
    """Orifice means per fill for the large sizes: phi and V_z each `*_dip` lower at 0.3 Hz than
    at 0 and 1 Hz, the momentum P_z = rho_s phi V_z (downwards), each fill with `noise` relative
    scatter (the fill's own offset shared by its three f, as in a paired study)."""
    import xarray as xr
    rng = np.random.default_rng(seed)
    large = [D for D in SIZES if D > 4.8 * d]
    shape = (len(large), len(FREQS), fills)
    base = rng.normal(0.0, 0.02, (len(large), 1, fills))          # the fill's offset
    at = np.array([[0.0, 1.0, 0.0]]).reshape(1, 3, 1)
    phi = 0.55 * (1 + base) * (1 - phi_dip * at) * (1 + rng.normal(0, noise, shape))
    vz = -0.25 * (1 - vz_dip * at) * (1 + rng.normal(0, noise, shape))
    dims = ("D", "f", "replicate")
    return xr.Dataset({"orifice_volume_fraction_mean_run": (dims, phi),
                       "orifice_velocity_z_mean_run": (dims, vz),
                       "orifice_momentum_z_mean_run": (dims, 2655.0 * phi * vz)},
                      coords={"D": large, "f": FREQS})


@pytest.fixture(scope="module")
def large_flow():
    return flowrate_table(study(3, dip=0.05, noise=0.15), RULE)


@pytest.mark.parametrize("phi_dip, vz_dip, expected", [
    (0.06, 0.0, REPRODUCED),       # the paper: the flux dips at 0.3 Hz because phi does
    (0.0, 0.06, CONTRADICTED),     # the flux dips, but through V_z
    (0.0, 0.0, CONTRADICTED),      # no dip: resolved less than half the claimed depth
])
def test_claim_6_needs_a_flux_minimum_carried_by_phi(large_flow, phi_dip, vz_dip, expected):
    from silostudy.reduce.findings import claim6
    found = claim6(orifice_fields(6, phi_dip, vz_dip), large_flow, d)
    assert found.verdict == expected, found.detail


def test_claim_6_is_unresolved_with_noise_larger_than_the_dip(large_flow):
    from silostudy.reduce.findings import claim6
    found = claim6(orifice_fields(3, 0.06, 0.0, noise=0.1), large_flow, d)
    assert found.verdict == UNRESOLVED, found.detail
