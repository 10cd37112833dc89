"""Rule cc_tables: both codes' records and the variants' -> crosscheck.nc, sensitivity.nc and the
figure."""
import sys

import xarray as xr

from silostudy.io import write_netcdf, write_text
from silostudy.plots.crosscheck import crosscheck_figure
from silostudy.provenance import for_rule
from silostudy.reduce.crosscheck import crosscheck_markdown, crosscheck_table, sensitivity_table
from silostudy.reduce.intervals import FlowingRule
from silostudy.silo.config import case_label

sys.stderr = open(snakemake.log[0], "w")
p = snakemake.params
i = snakemake.input
rule = FlowingRule.of(p.flowrate)
baseline = [xr.load_dataset(f) for f in i.baseline]
runs = [xr.load_dataset(f) for f in i.variants]
ends = [sum(p.runs_per_variant[:k + 1]) for k in range(len(p.variants))]
variants = {name: runs[end - n:end]
            for name, n, end in zip(p.variants, p.runs_per_variant, ends)}
liggghts = [xr.load_dataset(f) for f in i.liggghts]
table = crosscheck_table(baseline, liggghts, rule)


def of_case(runs):
    return [r for r in runs if case_label(r.attrs["orifice_diameter"],
                                          r.attrs["rotation_frequency"]) == p.sensitivity_case]


sens = sensitivity_table(of_case(baseline), variants, rule, of_case(liggghts))
sens.attrs["case"] = p.sensitivity_case
prov = for_rule(snakemake)
write_netcdf(table, snakemake.output.table, provenance=prov)
write_netcdf(sens, snakemake.output.sensitivity, provenance=prov)
crosscheck_figure(table, sens, snakemake.output.figure, d=float(p.grain_diameter))
write_text(crosscheck_markdown(table, sens, float(p.grain_diameter)),
           snakemake.output.markdown)
print(table, sens, file=sys.stderr)
