"""Rule cc_liggghts: a silostudy fill -> the same discharge in LIGGGHTS -> discharge.nc."""
import sys
from pathlib import Path

import xarray as xr

from silostudy.io import write_netcdf
from silostudy.liggghts import run_discharge
from silostudy.provenance import for_rule
from silostudy.silo.config import load_study

sys.stderr = open(snakemake.log[0], "w")
p = snakemake.params
out = Path(snakemake.output[0])
record = run_discharge(out.parent / "work", load_study(snakemake.input.config),
                       xr.load_dataset(snakemake.input.fill), p.diameter, p.frequency,
                       p.executable)
write_netcdf(record, out, provenance=for_rule(snakemake))
print(record, file=sys.stderr)
