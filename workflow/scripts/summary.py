"""Rule summary: flowrate.nc, fits.nc, findings.nc -> tables/summary.md (the README's block)."""
import sys

import xarray as xr

from silostudy.io import write_text
from silostudy.reduce.summary import summary_markdown

sys.stderr = open(snakemake.log[0], "w")
i = snakemake.input
text = summary_markdown(xr.load_dataset(i.flowrate), xr.load_dataset(i.fits),
                        xr.load_dataset(i.findings))
write_text(text, snakemake.output[0])
print(f"wrote {snakemake.output[0]}", file=sys.stderr)
