# The speed-accuracy trade study (config/tradeoff.yaml): ladders of one lever at a time, every
# rung run for the same fill seeds as its reference (paired replicates), a pilot of every rung
# first, then the replicates each lever needs for its precision targets, within the budget
# (checkpoint tradeoff_plan). silostudy.tradeoff holds the rungs, the table and the plan.
import os
import sys

import yaml

from silostudy.silo.config import study_from_dict
from silostudy.tradeoff import kind_of, rungs_of, simulations
from silostudy.validate import ConfigError

TROOT = f"results/{config['study']}"
# the package's CLI with the interpreter that runs Snakemake (no reliance on PATH)
SILOSTUDY = f"{sys.executable} -m silostudy.cli"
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
    SIMS, RUNG_SIM = simulations(BASE, LEVERS)
    for doc in SIMS.values():
        study_from_dict(dict(doc))
except ConfigError as exc:
    raise WorkflowError(f"invalid trade-study config: {exc}")

CASES = [(float(D), float(f)) for D, f in config["cases"]]
CASE_LABELS = [f"D{D * 1e3:g}mm_f{f:g}Hz" for D, f in CASES]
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


PILOT = [(sim, case, r, width_of(lv, v)) for lv, v in RUNGS
         for sim in [RUNG_SIM[(lv, v)]] for case in CASE_LABELS for r in range(REPS["pilot"])]
PILOT = sorted(set(PILOT))


rule tradeoff:
    input:
        f"{TROOT}/tradeoff.nc",
        f"{TROOT}/tradeoff.png",
        f"{TROOT}/certified.nc",
        f"{TROOT}/certified.html",
        f"{TROOT}/tradeoff.html",
        f"{TROOT}/profiles.md",
        f"{TROOT}/stability.nc",


rule stability:
    """The measured stability map of the time integration (silostudy.stability)."""
    output:
        table=f"{TROOT}/stability.nc",
        figure=report(f"{TROOT}/stability.png", caption="../report/stability.rst",
                      category="Speed and accuracy"),
    log:
        f"{TROOT}/logs/stability.log",
    benchmark:
        f"{TROOT}/benchmarks/stability.tsv"
    params:
        cli=SILOSTUDY,
    shell:
        "{params.cli} stability --out {output.table} > {log} 2>&1"


rule tradeoff_config:
    output:
        f"{TROOT}/sims/{{sim}}/study.yaml",
    params:
        doc=lambda wc: SIMS[wc.sim],
    log:
        f"{TROOT}/logs/config-{{sim}}.log",
    script:
        "../scripts/write_yaml.py"


rule tradeoff_fill:
    input:
        f"{TROOT}/sims/{{sim}}/study.yaml",
    output:
        f"{TROOT}/sims/{{sim}}/fill-seed{{seed}}.nc",
    log:
        f"{TROOT}/logs/fill-{{sim}}-seed{{seed}}.log",
    benchmark:
        f"{TROOT}/benchmarks/fill-{{sim}}-seed{{seed}}.tsv"
    params:
        cli=SILOSTUDY,
    shell:
        "{params.cli} fill {input} --seed {wildcards.seed} --out {output} 2> {log}"


rule tradeoff_discharge:
    input:
        config=f"{TROOT}/sims/{{sim}}/study.yaml",
        fill=f"{TROOT}/sims/{{sim}}/fill-seed{{seed}}.nc",
    output:
        discharge=f"{TROOT}/sims/{{sim}}/D{{D}}mm_f{{f}}Hz/seed{{seed}}/discharge.nc",
        snapshots=f"{TROOT}/sims/{{sim}}/D{{D}}mm_f{{f}}Hz/seed{{seed}}/snapshots.nc",
    params:
        cli=SILOSTUDY,
        diameter=lambda wc: float(wc.D) / 1000.0,
        out=lambda wc, output: os.path.dirname(output[0]),
    log:
        f"{TROOT}/logs/discharge-{{sim}}-D{{D}}mm_f{{f}}Hz-seed{{seed}}.log",
    benchmark:
        f"{TROOT}/benchmarks/discharge-{{sim}}-D{{D}}mm_f{{f}}Hz-seed{{seed}}.tsv"
    shell:
        "{params.cli} discharge {input.config} --fill {input.fill} --diameter {params.diameter} "
        "--frequency {wildcards.f} --out {params.out} 2> {log}"


rule tradeoff_cg:
    input:
        snapshots=f"{TROOT}/sims/{{sim}}/{{case}}/seed{{seed}}/snapshots.nc",
        discharge=f"{TROOT}/sims/{{sim}}/{{case}}/seed{{seed}}/discharge.nc",
    output:
        fields=f"{TROOT}/cg/{{sim}}/w{{width}}/{{case}}/seed{{seed}}/cg_fields.nc",
        orifice=f"{TROOT}/cg/{{sim}}/w{{width}}/{{case}}/seed{{seed}}/cg_orifice.nc",
        pressure=f"{TROOT}/cg/{{sim}}/w{{width}}/{{case}}/seed{{seed}}/kinetic_pressure.nc",
    params:
        settings=lambda wc: {**{k: v for k, v in BASE.get("coarse_graining", {}).items()
                                if k in ("nr", "nz")},
                             "width": float(wc.width) * 0.5 * BASE["grains"]["diameter"],
                             **{k: BASE.get("flowrate", {})[k] for k in ("skip", "max_fraction")
                                if k in BASE.get("flowrate", {})}},
    log:
        f"{TROOT}/logs/cg-{{sim}}-w{{width}}-{{case}}-seed{{seed}}.log",
    benchmark:
        f"{TROOT}/benchmarks/cg-{{sim}}-w{{width}}-{{case}}-seed{{seed}}.tsv"
    script:
        "../scripts/coarse_grain.py"


def entry_inputs(runs):
    return {"discharges": [f"{run_paths(s, c, r)[0]}/discharge.nc" for s, c, r, w in runs],
            "pressures": [f"{run_paths(s, c, r, w)[1]}/kinetic_pressure.nc" for s, c, r, w in runs]}


checkpoint tradeoff_plan:
    """Replicates per simulation: Stein's rule per lever on the pilot's paired errors, within
    the budget (silostudy.tradeoff.plan_replicates)."""
    input:
        **entry_inputs(PILOT),
    output:
        f"{TROOT}/plan.yaml",
    params:
        runs=PILOT,
        levers=LEVERS,
        rung_sim={f"{lv}={v:g}": s for (lv, v), s in RUNG_SIM.items()},
        cases=CASES,
        seeds=SEEDS,
        replicates=REPS,
        targets=TARGETS,
        flowrate=BASE.get("flowrate", {}),
        root=TROOT,
    log:
        f"{TROOT}/logs/tradeoff_plan.log",
    script:
        "../scripts/tradeoff_plan.py"


def planned_runs():
    with open(checkpoints.tradeoff_plan.get().output[0]) as fh:
        plan = yaml.safe_load(fh)
    return sorted({(RUNG_SIM[(lv, v)], case, r, width_of(lv, v)) for lv, v in RUNGS
                   for case in CASE_LABELS for r in range(plan[RUNG_SIM[(lv, v)]])})


rule tradeoff_table:
    input:
        unpack(lambda wc: entry_inputs(planned_runs())),
    output:
        table=f"{TROOT}/tradeoff.nc",
        values=f"{TROOT}/tradeoff_runs.nc",
        figure=report(f"{TROOT}/tradeoff.png", caption="../report/tradeoff.rst",
                      category="Speed and accuracy"),
        certified=f"{TROOT}/certified.nc",
        profiles=f"{TROOT}/profiles.md",
    params:
        runs=lambda wc: planned_runs(),
        levers=LEVERS,
        rung_sim={f"{lv}={v:g}": s for (lv, v), s in RUNG_SIM.items()},
        cases=CASES,
        seeds=SEEDS,
        targets=TARGETS,
        flowrate=BASE.get("flowrate", {}),
        root=TROOT,
    log:
        f"{TROOT}/logs/tradeoff_table.log",
    script:
        "../scripts/tradeoff_table.py"


rule tradeoff_html:
    input:
        f"{TROOT}/{{name}}.nc",
    output:
        report(f"{TROOT}/{{name}}.html", caption="../report/table.rst",
               category="Speed and accuracy"),
    wildcard_constraints:
        name="tradeoff|certified",
    log:
        f"{TROOT}/logs/html-{{name}}.log",
    script:
        "../scripts/table_html.py"
