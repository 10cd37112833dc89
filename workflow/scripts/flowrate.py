"""Rule flowrate: every discharge.nc -> flowrate.nc."""
import sys

import xarray as xr

from silostudy.io import write_netcdf
from silostudy.provenance import for_rule
from silostudy.reduce.flowrate import flowrate_table
from silostudy.reduce.intervals import FlowingRule

sys.stderr = open(snakemake.log[0], "w")
runs = [xr.load_dataset(p) for p in snakemake.input]
table = flowrate_table(runs, FlowingRule.of(snakemake.params.settings))
write_netcdf(table, snakemake.output[0], provenance=for_rule(snakemake))
print(table, file=sys.stderr)
