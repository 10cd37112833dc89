# Shared names: the validated study, the hashes that key the outputs, the sweep's runs.
import json
import os
import sys

import yaml

from silostudy import cost
from silostudy.cost import discharge_minutes
from silostudy.plan import Precision
from silostudy.silo.config import physics_doc, study_from_dict
from silostudy.validate import ConfigError

try:
    STUDY = study_from_dict(config)
except ConfigError as exc:
    raise WorkflowError(f"invalid config: {exc}")
if "sweep" not in config or "discharge" not in config:
    raise WorkflowError("invalid config: key 'sweep' and key 'discharge' are required for a study")

NAME = config["study"]
ROOT = f"results/{NAME}"
# outputs are keyed by a hash of the physics they depend on: changing a physical parameter
# gives new paths (so new jobs); editing the sweep adds or drops runs only.
PHYSICS = STUDY.physics_hash()
PROTOCOL = STUDY.discharge_hash()
# what every table records of where it came from (silostudy.provenance)
PROVENANCE = {"study": config["study"], "physics_hash": PHYSICS, "protocol_hash": PROTOCOL,
              "config_files": [str(p) for p in workflow.configfiles]}
SWEEP = config["sweep"]
SEEDS = config["fill"]["seeds"]
REPLICATES = int(SWEEP.get("replicates", 1))
THREADS = int(config.get("threads", 1))
def mm(D):
    """Orifice diameter in m -> the mm label used in paths."""
    return f"{D * 1e3:g}"


# the first stage: `replicates` fills of every run, or the precision block's pilot; the plan
# (checkpoint `plan`, workflow/rules/precision.smk) may then add replicates per orifice
PRECISION = Precision.of(config.get("precision"), REPLICATES)
PILOT = PRECISION.pilot_replicates
CELLS = [(mm(D), f"{f:g}") for D in SWEEP["diameters"] for f in SWEEP["frequencies"]]
PILOT_RUNS = [(D, f, r) for D, f in CELLS for r in range(PILOT)]
_snap = SWEEP.get("snapshot_runs", [])
SNAPSHOT_RUNS = set(CELLS) if _snap == "all" else {(mm(D), f"{f:g}") for D, f in _snap}


def run_dir(D, f, r):
    """Runs that write snapshots live under snap/ (their rule has a second output)."""
    kind = "snap" if (D, f) in SNAPSHOT_RUNS else "plain"
    return f"{ROOT}/runs/{PROTOCOL}/{kind}/D{D}mm_f{f}Hz_r{r}"


def fill_of(wildcards):
    """Replicate r starts from fill seed r of fill.seeds."""
    seed = SEEDS[int(wildcards.r)]
    return f"{ROOT}/fill/{PHYSICS}/seed{seed}.nc"


def planned_runs():
    """Every (D, f, r) of the study once the plan is known (evaluated after the checkpoint)."""
    with open(checkpoints.plan.get().output.replicates) as fh:
        replicates = yaml.safe_load(fh)
    return [(D, f, r) for D, f in CELLS for r in range(int(replicates[D]))]


def planned_discharges(wildcards=None):
    return [f"{run_dir(D, f, r)}/discharge.nc" for D, f, r in planned_runs()]


def cg_dir(D, f, r):
    """Where the coarse-graining of snapshot run (D, f, r) goes."""
    return f"{ROOT}/cg/{PROTOCOL}/D{D}mm_f{f}Hz_r{r}"


def planned_cg_dirs(wildcards=None):
    return [cg_dir(D, f, r) for D, f, r in planned_runs() if (D, f) in SNAPSHOT_RUNS]


def pilot_cg(wildcards=None):
    """The pilot's CG summaries, when a precision target needs <p_k>."""
    if not PRECISION.needs_fields:
        return []
    return [f"{cg_dir(D, f, r)}/kinetic_pressure.nc" for D, f, r in PILOT_RUNS
            if (D, f) in SNAPSHOT_RUNS]


HAS_FIELDS = bool(SNAPSHOT_RUNS)


def estimated_minutes(fraction=1.0):
    """Cluster runtime of a discharge (fraction 0.5: a fill) job (silostudy.cost)."""
    return discharge_minutes(STUDY, THREADS, fraction)


def cg_minutes():
    """Cluster runtime of a coarse-graining job (silostudy.cost)."""
    return cost.cg_minutes(STUDY)
