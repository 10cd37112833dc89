"""Rule figures: tables -> Figs. 2-5 (PNG and PDF)."""
import sys
from pathlib import Path

import xarray as xr

from silostudy.plots import flow

sys.stderr = open(snakemake.log[0], "w")
opts = snakemake.params.figures
table = xr.load_dataset(snakemake.input.flowrate)
fits = xr.load_dataset(snakemake.input.fits)
contrasts = xr.load_dataset(snakemake.input.contrasts)
runs = [xr.load_dataset(p) for p in snakemake.input.discharges]
out = snakemake.output
flow.fig2_discharged_mass(runs, out.fig2_discharged_mass)
flow.fig3_flow_rate_vs_diameter(table, fits, out.fig3_flow_rate_vs_diameter,
                                opts.get("fig3_frequencies", (0.1, 0.3, 1.0)))
flow.fig4_normalised_flow_rate(table, contrasts, out.fig4_normalised_flow_rate)
flow.fig5_large_orifices(contrasts, out.fig5_large_orifices, opts.get("fig5_diameters"))
