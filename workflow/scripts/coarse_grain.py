"""Rule coarse_grain: snapshots.nc + discharge.nc -> cg_fields.nc, cg_orifice.nc, kinetic_pressure.nc
(a run recorded as unstable passes its mark on to the three)."""
import time

from silostudy.io import write_netcdf
from silostudy.provenance import for_rule
from silostudy.reduce.cgfields import CGSettings, RunFields
from silostudy.silo.unstable import problem_of, write_marker

log = open(snakemake.log[0], "w")
settings = dict(snakemake.params.settings)
if "times" in settings:
    settings["times"] = tuple(settings["times"])
start = time.perf_counter()


def progress(k, n):
    if k % 10 == 0 or k == n - 1:
        print(f"frame {k + 1} / {n}, {time.perf_counter() - start:.1f} s", file=log, flush=True)


problem = problem_of(snakemake.input.snapshots)
if problem is not None:
    for path in snakemake.output:
        write_marker(path, problem)
    print(f"the run was recorded as unstable: {problem}", file=log)
else:
    run = RunFields(snakemake.input.snapshots, snakemake.input.discharge,
                    CGSettings(**settings)).compute(progress)
    prov = for_rule(snakemake)   # the inputs' hashes, once
    write_netcdf(run.fields, snakemake.output.fields, provenance=prov)
    write_netcdf(run.mean, snakemake.output.orifice, provenance=prov)
    write_netcdf(run.summary, snakemake.output.pressure, provenance=prov)
    print(run.summary, file=log)
