# Fill once per seed (closed bottom), then one discharge per (D, f, replicate).


rule fill_config:
    """The part of the config a fill depends on, as a YAML file keyed by its hash. (One rule per
    file: a new discharge protocol must not rewrite the fill's config and so rerun the fill.)"""
    output:
        f"{ROOT}/config/fill-{PHYSICS}.yaml",
    log:
        f"{ROOT}/logs/fill_config-{PHYSICS}.log",
    benchmark:
        f"{ROOT}/benchmarks/fill_config-{PHYSICS}.tsv"
    params:
        # canonical text (sorted keys): a config that only reorders its keys changes no param
        doc=lambda wc: json.dumps(physics_doc(config, False), sort_keys=True),
        hashes=f"physics {PHYSICS}",
    conda:
        ENV
    script:
        "../scripts/study_config.py"


rule discharge_config:
    """The part of the config a discharge depends on, as a YAML file keyed by its hash."""
    output:
        f"{ROOT}/config/discharge-{PROTOCOL}.yaml",
    log:
        f"{ROOT}/logs/discharge_config-{PROTOCOL}.log",
    benchmark:
        f"{ROOT}/benchmarks/discharge_config-{PROTOCOL}.tsv"
    params:
        doc=lambda wc: json.dumps(physics_doc(config, True), sort_keys=True),
        hashes=f"physics {PHYSICS}, protocol {PROTOCOL}",
    conda:
        ENV
    script:
        "../scripts/study_config.py"


rule fill:
    """Rain N grains into the closed silo and let them settle."""
    input:
        config=rules.fill_config.output[0],
    output:
        f"{ROOT}/fill/{PHYSICS}/seed{{seed}}.nc",
    log:
        f"{ROOT}/logs/fill-{PHYSICS}-seed{{seed}}.log",
    benchmark:
        f"{ROOT}/benchmarks/fill-{PHYSICS}-seed{{seed}}.tsv"
    threads: THREADS
    resources:
        mem_mb=lambda wc: 500 + STUDY.count // 200,
        runtime=lambda wc: estimated_minutes(0.5),
    params:
        cli=SILOSTUDY,
    conda:
        ENV
    shell:
        "{params.cli} fill {input.config} --seed {wildcards.seed} --threads {threads} "
        "--out {output} 2> {log}"


DISCHARGE_CMD = (
    "{params.cli} discharge {input.config} --fill {input.fill} --diameter {params.diameter} "
    "--frequency {wildcards.f} --threads {threads} --snapshots {params.snapshots} "
    "--out {params.out} 2> {log}"
)


rule discharge:
    """Open the orifice, turn the bottom, record M(t)."""
    input:
        config=rules.discharge_config.output[0],
        fill=fill_of,
    output:
        f"{ROOT}/runs/{PROTOCOL}/plain/D{{D}}mm_f{{f}}Hz_r{{r}}/discharge.nc",
    params:
        cli=SILOSTUDY,
        diameter=lambda wc: float(wc.D) / 1000.0,
        snapshots="off",
        out=lambda wc, output: os.path.dirname(output[0]),
    log:
        f"{ROOT}/logs/discharge-{PROTOCOL}-D{{D}}mm_f{{f}}Hz_r{{r}}.log",
    benchmark:
        f"{ROOT}/benchmarks/discharge-{PROTOCOL}-D{{D}}mm_f{{f}}Hz_r{{r}}.tsv"
    threads: THREADS
    resources:
        mem_mb=lambda wc: 500 + STUDY.count // 100,
        runtime=lambda wc: estimated_minutes(),
    conda:
        ENV
    shell:
        DISCHARGE_CMD


use rule discharge as discharge_with_snapshots with:
    output:
        discharge=f"{ROOT}/runs/{PROTOCOL}/snap/D{{D}}mm_f{{f}}Hz_r{{r}}/discharge.nc",
        snapshots=f"{ROOT}/runs/{PROTOCOL}/snap/D{{D}}mm_f{{f}}Hz_r{{r}}/snapshots.nc",
    params:
        cli=SILOSTUDY,
        diameter=lambda wc: float(wc.D) / 1000.0,
        snapshots="config",
        out=lambda wc, output: os.path.dirname(output[0]),
