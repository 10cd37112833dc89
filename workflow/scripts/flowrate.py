"""Rule flowrate: every discharge.nc -> flowrate.nc."""
import sys

import xarray as xr

from silostudy.io import write_netcdf
from silostudy.reduce.flowrate import FlowRateSettings, flowrate_table

sys.stderr = open(snakemake.log[0], "w")
runs = [xr.load_dataset(p) for p in snakemake.input]
table = flowrate_table(runs, FlowRateSettings(**snakemake.params.settings))
write_netcdf(table, snakemake.output[0])
print(table, file=sys.stderr)
