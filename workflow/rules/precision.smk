# The second stage (silostudy.plan): after the pilot replicates, Stein's rule per target decides
# how many fills each orifice gets, within the budget; the DAG then runs them. Without a
# precision block the plan is `sweep.replicates` of everything and adds nothing.


checkpoint plan:
    """How many replicates each orifice needs: Stein's two-stage rule, capped by the budget."""
    input:
        discharges=[f"{run_dir(D, f, r)}/discharge.nc" for D, f, r in PILOT_RUNS],
        fields=pilot_cg(),
    output:
        replicates=f"{ROOT}/plan/replicates.yaml",
        plan=f"{ROOT}/plan/plan.nc",
    params:
        provenance=PROVENANCE,
        precision=config.get("precision", {}),
        replicates=PILOT,
        cells=CELLS,
        seeds=SEEDS,
        threads=THREADS,
        benchmarks=[f"{ROOT}/benchmarks/discharge-{PROTOCOL}-D{D}mm_f{f}Hz_r{r}.tsv"
                    for D, f, r in PILOT_RUNS],
        fill_benchmarks=[f"{ROOT}/benchmarks/fill-{PHYSICS}-seed{SEEDS[r]}.tsv"
                         for r in range(PILOT)],
        flowrate=config.get("flowrate", {}),
    log:
        f"{ROOT}/logs/plan.log",
    conda:
        ENV
    script:
        "../scripts/plan.py"


rule precision:
    """Every target with the half-width it reached, met or cut short by the budget."""
    input:
        plan=rules.plan.output.plan,
        flowrate=f"{ROOT}/tables/flowrate.nc",
        contrasts=f"{ROOT}/tables/contrasts.nc",
        fields=[f"{ROOT}/tables/kinetic_pressure.nc"] if HAS_FIELDS else [],
    output:
        f"{ROOT}/tables/precision.nc",
    params:
        provenance=PROVENANCE,
    log:
        f"{ROOT}/logs/precision.log",
    conda:
        ENV
    script:
        "../scripts/precision.py"
