# Shared names of the trade study (workflow/rules/tradeoff.smk): the rungs, their simulations,
# the paths of a run, the pilot and the planned runs.
import yaml

from silostudy.silo.config import case_label, study_from_dict
from silostudy.tradeoff import check_statistics_levers, kind_of, rungs_of, simulations
from silostudy.validate import ConfigError

TROOT = f"results/{config['study']}"
BASE = config["base"]
LEVERS = config["levers"]
REPS = config["replicates"]
TARGETS = config.get("targets", {})
SEEDS = BASE["fill"]["seeds"]
try:
    study_from_dict(dict(BASE))
    for lever, spec in LEVERS.items():
        if spec["reference"] not in spec["rungs"]:
            raise ConfigError(f"key 'levers.{lever}.reference': {spec['reference']}; allowed: one "
                              f"of its rungs {spec['rungs']}")
    if REPS["max"] > len(SEEDS):
        raise ConfigError(f"key 'replicates.max': {REPS['max']}; allowed: at most the number of "
                          f"base.fill.seeds ({len(SEEDS)})")
    check_statistics_levers(BASE, LEVERS)
    SIMS, RUNG_SIM = simulations(BASE, LEVERS)
    for doc in SIMS.values():
        study_from_dict(dict(doc))
except ConfigError as exc:
    raise WorkflowError(f"invalid trade-study config: {exc}")

CASES = [(float(D), float(f)) for D, f in config["cases"]]
CASE_LABELS = [case_label(D, f) for D, f in CASES]
for _q, _per_case in TARGETS.items():
    for _case in _per_case:
        if _case not in CASE_LABELS:
            raise WorkflowError(f"invalid trade-study config: key 'targets.{_q}.{_case}': allowed: "
                                f"one of the cases {CASE_LABELS}")
RUNGS = rungs_of(LEVERS)


def width_of(lever, value):
    """Coarse-graining width in grain radii of a rung (cg_width rungs vary it)."""
    return value if kind_of(lever, LEVERS[lever]) == "cg_width" else 1.0


def run_paths(sim, case, r, width=1.0):
    run = f"{TROOT}/sims/{sim}/{case}/seed{SEEDS[r]}"
    cg = f"{TROOT}/cg/{sim}/w{width:g}/{case}/seed{SEEDS[r]}"
    return run, cg


# every run the study can have (all seeds): a resumed study's plan keeps the fills it finds
# of these (silostudy.tradeoff.fills_on_disk); not an input of the plan, so that a finished
# study stays finished
EVERY_RUN = sorted({(RUNG_SIM[(lv, v)], case, r, width_of(lv, v)) for lv, v in RUNGS
                    for case in CASE_LABELS for r in range(len(SEEDS))})
PILOT = [run for run in EVERY_RUN if run[2] < REPS["pilot"]]


def entry_inputs(runs):
    return {"discharges": [f"{run_paths(s, c, r)[0]}/discharge.nc" for s, c, r, w in runs],
            "pressures": [f"{run_paths(s, c, r, w)[1]}/kinetic_pressure.nc" for s, c, r, w in runs]}


def planned_runs():
    with open(checkpoints.tradeoff_plan.get().output[0]) as fh:
        plan = yaml.safe_load(fh)
    # a plan from before a lever was added lacks its simulations: the pilot (the checkpoint
    # reruns once they exist)
    return sorted({(RUNG_SIM[(lv, v)], case, r, width_of(lv, v)) for lv, v in RUNGS
                   for case in CASE_LABELS
                   for r in range(plan.get(RUNG_SIM[(lv, v)], REPS["pilot"]))})
