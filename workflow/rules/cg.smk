# Coarse-graining of the snapshot runs: per-run fields, then the (D, f) table of <p_k>.

CG_SETTINGS = {k: v for k, v in config.get("coarse_graining", {}).items()
               if k in ("width", "cutoff_widths", "nr", "nz", "times")}
CG_SETTINGS.update({k: config.get("flowrate", {})[k] for k in ("skip", "max_fraction")
                    if k in config.get("flowrate", {})})



rule coarse_grain:
    """Fields at chosen times, time-averaged maps and orifice profiles, <p_k> near the orifice."""
    input:
        snapshots=f"{ROOT}/runs/{PROTOCOL}/snap/D{{D}}mm_f{{f}}Hz_r{{r}}/snapshots.nc",
        discharge=f"{ROOT}/runs/{PROTOCOL}/snap/D{{D}}mm_f{{f}}Hz_r{{r}}/discharge.nc",
    output:
        fields=f"{ROOT}/cg/{PROTOCOL}/D{{D}}mm_f{{f}}Hz_r{{r}}/cg_fields.nc",
        orifice=f"{ROOT}/cg/{PROTOCOL}/D{{D}}mm_f{{f}}Hz_r{{r}}/cg_orifice.nc",
        pressure=f"{ROOT}/cg/{PROTOCOL}/D{{D}}mm_f{{f}}Hz_r{{r}}/kinetic_pressure.nc",
    params:
        provenance=PROVENANCE,
        settings=CG_SETTINGS,
    resources:
        mem_mb=lambda wc: 1000 + STUDY.count // 50,   # one frame at a time, plus the grid
        runtime=lambda wc: cg_minutes(),
    log:
        f"{ROOT}/logs/cg-{PROTOCOL}-D{{D}}mm_f{{f}}Hz_r{{r}}.log",
    benchmark:
        f"{ROOT}/benchmarks/cg-{PROTOCOL}-D{{D}}mm_f{{f}}Hz_r{{r}}.tsv"
    conda:
        ENV
    script:
        "../scripts/coarse_grain.py"


rule kinetic_pressure:
    """<p_k>, orifice means and the mass-flow index per (D, f, replicate) and over replicates,
    with 95% intervals, and the orifice mass-flux check: one table."""
    input:
        lambda wc: [f"{d}/kinetic_pressure.nc" for d in planned_cg_dirs()],
    output:
        f"{ROOT}/tables/kinetic_pressure.nc",
    params:
        provenance=PROVENANCE,
    log:
        f"{ROOT}/logs/kinetic_pressure.log",
    benchmark:
        f"{ROOT}/benchmarks/kinetic_pressure.tsv"
    conda:
        ENV
    script:
        "../scripts/kinetic_pressure.py"
