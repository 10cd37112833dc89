"""Rule contrasts: flowrate.nc (+ kinetic_pressure.nc) -> contrasts.nc."""
import sys

import xarray as xr

from silostudy.io import write_netcdf
from silostudy.provenance import for_rule
from silostudy.reduce.contrasts import study_contrasts

sys.stderr = open(snakemake.log[0], "w")
fields = xr.load_dataset(snakemake.input.fields[0]) if snakemake.input.fields else None
table = study_contrasts(xr.load_dataset(snakemake.input.flowrate), fields)
write_netcdf(table, snakemake.output[0], provenance=for_rule(snakemake))
print(table, file=sys.stderr)
