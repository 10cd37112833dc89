"""Rule summary: flowrate.nc, fits.nc, findings.nc -> tables/summary.md (the README's block)."""
import os
import sys

import xarray as xr

from silostudy.reduce.summary import summary_markdown

sys.stderr = open(snakemake.log[0], "w")
i = snakemake.input
text = summary_markdown(xr.load_dataset(i.flowrate), xr.load_dataset(i.fits),
                        xr.load_dataset(i.findings))
tmp = snakemake.output[0] + ".partial"
with open(tmp, "w", encoding="utf-8") as fh:
    fh.write(text)
os.replace(tmp, snakemake.output[0])
print(f"wrote {snakemake.output[0]}", file=sys.stderr)
