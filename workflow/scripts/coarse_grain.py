"""Rule coarse_grain: snapshots.nc + discharge.nc -> cg_fields.nc, cg_orifice.nc, kinetic_pressure.nc."""
import time

from silostudy.io import write_netcdf
from silostudy.provenance import for_rule
from silostudy.reduce.cgfields import CGSettings, RunFields

log = open(snakemake.log[0], "w")
settings = dict(snakemake.params.settings)
if "times" in settings:
    settings["times"] = tuple(settings["times"])
start = time.perf_counter()


def progress(k, n):
    if k % 10 == 0 or k == n - 1:
        print(f"frame {k + 1} / {n}, {time.perf_counter() - start:.1f} s", file=log, flush=True)


run = RunFields(snakemake.input.snapshots, snakemake.input.discharge,
                CGSettings(**settings)).compute(progress)
prov = for_rule(snakemake)   # the inputs' hashes, once
write_netcdf(run.fields, snakemake.output.fields, provenance=prov)
write_netcdf(run.mean, snakemake.output.orifice, provenance=prov)
write_netcdf(run.summary, snakemake.output.pressure, provenance=prov)
print(run.summary, file=log)
