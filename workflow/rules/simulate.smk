# Fill once per seed (closed bottom), then one discharge per (D, f, replicate).


rule study_config:
    """The parts of the config a fill / a discharge depends on, as YAML files keyed by hash."""
    output:
        fill=f"{ROOT}/config/fill-{PHYSICS}.yaml",
        discharge=f"{ROOT}/config/discharge-{PROTOCOL}.yaml",
    log:
        f"{ROOT}/logs/study_config-{PROTOCOL}.log",
    benchmark:
        f"{ROOT}/benchmarks/study_config-{PROTOCOL}.tsv"
    params:
        fill=lambda wc: physics_doc(config, False),
        discharge=lambda wc: physics_doc(config, True),
        hashes=f"physics {PHYSICS}, protocol {PROTOCOL}",
    conda:
        ENV
    script:
        "../scripts/study_config.py"


rule fill:
    """Rain N grains into the closed silo and let them settle."""
    input:
        config=rules.study_config.output.fill,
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
        config=rules.study_config.output.discharge,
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
