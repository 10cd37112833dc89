"""Rule findings: flowrate.nc, fits.nc (+ kinetic_pressure.nc) -> findings.nc."""
import sys

import xarray as xr

from silostudy.io import write_netcdf
from silostudy.provenance import for_rule
from silostudy.reduce.findings import findings_table

sys.stderr = open(snakemake.log[0], "w")
fields = xr.load_dataset(snakemake.input.fields[0]) if snakemake.input.fields else None
table = findings_table(xr.load_dataset(snakemake.input.flowrate),
                       xr.load_dataset(snakemake.input.fits), fields)
write_netcdf(table, snakemake.output[0], provenance=for_rule(snakemake))
for claim, verdict, detail in zip(table.claim.values, table.verdict.values, table.detail.values):
    print(f"claim {claim}: {verdict}: {detail}", file=sys.stderr)
