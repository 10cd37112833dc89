# The speed-accuracy trade study (config/tradeoff.yaml): ladders of one lever at a time, every
# rung run for the same fill seeds as its reference (paired replicates), a pilot of every rung
# first, then the replicates each lever needs for its precision targets, within the budget
# (checkpoint tradeoff_plan). silostudy.tradeoff holds the rungs, the table and the plan; the
# shared names are in tradeoff_common.smk.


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
    conda:
        ENV
    shell:
        "{params.cli} stability --out {output.table} > {log} 2>&1"


rule tradeoff_config:
    output:
        f"{TROOT}/sims/{{sim}}/study.yaml",
    params:
        doc=lambda wc: SIMS[wc.sim],
    log:
        f"{TROOT}/logs/config-{{sim}}.log",
    conda:
        ENV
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
    conda:
        ENV
    shell:
        "{params.cli} fill {input} --seed {wildcards.seed} --out {output} --record-unstable 2> {log}"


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
    conda:
        ENV
    shell:
        "{params.cli} discharge {input.config} --fill {input.fill} --diameter {params.diameter} "
        "--frequency {wildcards.f} --out {params.out} --record-unstable 2> {log}"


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
    conda:
        ENV
    script:
        "../scripts/coarse_grain.py"


checkpoint tradeoff_plan:
    """Replicates per simulation: Stein's rule per lever on the pilot's paired errors, within
    the budget, and never fewer than the fills a resumed study has already run
    (silostudy.tradeoff.plan_replicates)."""
    input:
        **entry_inputs(PILOT),
    output:
        f"{TROOT}/plan.yaml",
    params:
        runs=PILOT,
        every_run=EVERY_RUN,
        levers=LEVERS,
        rung_sim={f"{lv}={v:g}": s for (lv, v), s in RUNG_SIM.items()},
        cases=CASES,
        seeds=SEEDS,
        replicates=REPS,
        targets=TARGETS,
        flowrate=BASE.get("flowrate", {}),
        root=lambda wc, output: os.path.dirname(output[0]),
    log:
        f"{TROOT}/logs/tradeoff_plan.log",
    conda:
        ENV
    script:
        "../scripts/tradeoff_plan.py"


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
        root=lambda wc, output: os.path.dirname(output.table),
    log:
        f"{TROOT}/logs/tradeoff_table.log",
    conda:
        ENV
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
    conda:
        ENV
    script:
        "../scripts/table_html.py"
