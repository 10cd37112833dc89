"""Rule fits: flowrate.nc -> fits.nc."""
import sys

import xarray as xr

from silostudy.io import write_netcdf
from silostudy.provenance import for_rule
from silostudy.reduce.fits import fits_table

sys.stderr = open(snakemake.log[0], "w")
fits = fits_table(xr.load_dataset(snakemake.input[0]), draws=int(snakemake.params.draws))
write_netcdf(fits, snakemake.output[0], provenance=for_rule(snakemake))
print(fits, file=sys.stderr)
