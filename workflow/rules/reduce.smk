# Reducers: per-run records -> flowrate.nc -> fits.nc (pure functions in silostudy.reduce).


rule flowrate:
    """Q(D, f) over flowing windows, 95% CIs (batch means), clogged fraction."""
    input:
        DISCHARGES,
    output:
        f"{ROOT}/tables/flowrate.nc",
    params:
        settings=config.get("flowrate", {}),
    log:
        f"{ROOT}/logs/flowrate.log",
    benchmark:
        f"{ROOT}/benchmarks/flowrate.tsv"
    script:
        "../scripts/flowrate.py"


rule fits:
    """Eq. (1) per f, Dmin(f) and its extrapolation to f = 0."""
    input:
        rules.flowrate.output,
    output:
        f"{ROOT}/tables/fits.nc",
    log:
        f"{ROOT}/logs/fits.log",
    benchmark:
        f"{ROOT}/benchmarks/fits.tsv"
    script:
        "../scripts/fits.py"
