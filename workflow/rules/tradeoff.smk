# The speed-accuracy trade study (config/tradeoff.yaml): ladders of one lever at a time.
import os
import sys

import yaml

from silostudy.silo.config import study_from_dict
from silostudy.tradeoff import rung_doc, rung_name, simulation_of
from silostudy.validate import ConfigError

TROOT = f"results/{config['study']}"
SILOSTUDY = f"{sys.executable} -m silostudy.cli"
BASE = config["base"]
LEVERS = config["levers"]
try:
    study_from_dict(dict(BASE))
    SIMS = {}
    for lever, spec in LEVERS.items():
        if spec["reference"] not in spec["rungs"]:
            raise ConfigError(f"key 'levers.{lever}.reference': {spec['reference']}; allowed: one of "
                              f"its rungs {spec['rungs']}")
        for v in spec["rungs"]:
            SIMS[simulation_of(lever, v)] = rung_doc(BASE, lever, v)
    SIMS["base"] = rung_doc(BASE, "cg_width", 1.0)
    for doc in SIMS.values():
        study_from_dict(dict(doc))
except ConfigError as exc:
    raise WorkflowError(f"invalid trade-study config: {exc}")

CASES = [(f"{D * 1e3:g}", f"{f:g}") for D, f in config["cases"]]
RUNGS = [(lever, v) for lever, spec in LEVERS.items() for v in spec["rungs"]]


def cg_width_of(wc):
    lever, _, value = wc.rung.partition("-")
    return float(value) if lever == "cg_width" else 1.0


rule tradeoff:
    input:
        f"{TROOT}/tradeoff.nc",
        f"{TROOT}/tradeoff.png",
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
    shell:
        "{SILOSTUDY} stability --out {output.table} > {log} 2>&1"


rule tradeoff_config:
    output:
        f"{TROOT}/sims/{{sim}}/study.yaml",
    params:
        doc=lambda wc: SIMS[wc.sim],
    log:
        f"{TROOT}/logs/config-{{sim}}.log",
    run:
        with open(output[0], "w") as fh:
            yaml.safe_dump(params.doc, fh, sort_keys=True)
        open(log[0], "w").close()


rule tradeoff_fill:
    input:
        f"{TROOT}/sims/{{sim}}/study.yaml",
    output:
        f"{TROOT}/sims/{{sim}}/fill.nc",
    log:
        f"{TROOT}/logs/fill-{{sim}}.log",
    benchmark:
        f"{TROOT}/benchmarks/fill-{{sim}}.tsv"
    shell:
        "{SILOSTUDY} fill {input} --out {output} 2> {log}"


rule tradeoff_discharge:
    input:
        config=f"{TROOT}/sims/{{sim}}/study.yaml",
        fill=f"{TROOT}/sims/{{sim}}/fill.nc",
    output:
        discharge=f"{TROOT}/sims/{{sim}}/D{{D}}mm_f{{f}}Hz/discharge.nc",
        snapshots=f"{TROOT}/sims/{{sim}}/D{{D}}mm_f{{f}}Hz/snapshots.nc",
    params:
        diameter=lambda wc: float(wc.D) / 1000.0,
        out=lambda wc, output: os.path.dirname(output[0]),
    log:
        f"{TROOT}/logs/discharge-{{sim}}-D{{D}}mm_f{{f}}Hz.log",
    benchmark:
        f"{TROOT}/benchmarks/discharge-{{sim}}-D{{D}}mm_f{{f}}Hz.tsv"
    shell:
        "{SILOSTUDY} discharge {input.config} --fill {input.fill} --diameter {params.diameter} "
        "--frequency {wildcards.f} --out {params.out} 2> {log}"


def sim_of_rung(wc):
    lever, _, value = wc.rung.partition("-")
    return simulation_of(lever, float(value))


rule tradeoff_cg:
    input:
        snapshots=lambda wc: f"{TROOT}/sims/{sim_of_rung(wc)}/D{wc.D}mm_f{wc.f}Hz/snapshots.nc",
        discharge=lambda wc: f"{TROOT}/sims/{sim_of_rung(wc)}/D{wc.D}mm_f{wc.f}Hz/discharge.nc",
    output:
        fields=f"{TROOT}/cg/{{rung}}/D{{D}}mm_f{{f}}Hz/cg_fields.nc",
        orifice=f"{TROOT}/cg/{{rung}}/D{{D}}mm_f{{f}}Hz/cg_orifice.nc",
        pressure=f"{TROOT}/cg/{{rung}}/D{{D}}mm_f{{f}}Hz/kinetic_pressure.nc",
    params:
        settings=lambda wc: {**{k: v for k, v in BASE.get("coarse_graining", {}).items()
                                if k in ("nr", "nz")},
                             "width": cg_width_of(wc) * 0.5 * BASE["grains"]["diameter"],
                             **{k: BASE.get("flowrate", {})[k] for k in ("skip", "max_fraction")
                                if k in BASE.get("flowrate", {})}},
    log:
        f"{TROOT}/logs/cg-{{rung}}-D{{D}}mm_f{{f}}Hz.log",
    benchmark:
        f"{TROOT}/benchmarks/cg-{{rung}}-D{{D}}mm_f{{f}}Hz.tsv"
    script:
        "../scripts/coarse_grain.py"


rule tradeoff_table:
    input:
        discharges=[f"{TROOT}/sims/{simulation_of(lv, v)}/D{D}mm_f{f}Hz/discharge.nc"
                    for lv, v in RUNGS for D, f in CASES],
        orifices=[f"{TROOT}/cg/{rung_name(lv, v)}/D{D}mm_f{f}Hz/cg_orifice.nc"
                  for lv, v in RUNGS for D, f in CASES],
        pressures=[f"{TROOT}/cg/{rung_name(lv, v)}/D{D}mm_f{f}Hz/kinetic_pressure.nc"
                   for lv, v in RUNGS for D, f in CASES],
    output:
        table=f"{TROOT}/tradeoff.nc",
        figure=report(f"{TROOT}/tradeoff.png", caption="../report/tradeoff.rst",
                      category="Speed and accuracy"),
    params:
        rungs=[(lv, v, f"D{D}mm_f{f}Hz") for lv, v in RUNGS for D, f in CASES],
        sims=[simulation_of(lv, v) for lv, v in RUNGS for D, f in CASES],
        levers=LEVERS,
        flowrate=BASE.get("flowrate", {}),
        root=TROOT,
    log:
        f"{TROOT}/logs/tradeoff_table.log",
    script:
        "../scripts/tradeoff_table.py"
