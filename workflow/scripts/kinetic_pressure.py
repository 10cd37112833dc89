"""Rule kinetic_pressure: per-run kinetic_pressure.nc -> tables/kinetic_pressure.nc."""
import sys

import xarray as xr

from silostudy.io import write_netcdf
from silostudy.provenance import for_rule
from silostudy.reduce.cgfields import kinetic_pressure_table

sys.stderr = open(snakemake.log[0], "w")
table = kinetic_pressure_table([xr.load_dataset(p) for p in snakemake.input])
write_netcdf(table, snakemake.output[0], provenance=for_rule(snakemake))
print(table, file=sys.stderr)
