"""Rule precision: plan.nc and the final tables -> precision.nc (half-widths reached)."""
import sys

import xarray as xr

from silostudy.io import write_netcdf
from silostudy.provenance import for_rule
from silostudy.plan import precision_table

sys.stderr = open(snakemake.log[0], "w")
i = snakemake.input
fields = xr.load_dataset(i.fields[0]) if i.fields else None
table = precision_table(xr.load_dataset(i.plan), xr.load_dataset(i.flowrate), fields,
                        xr.load_dataset(i.contrasts))
write_netcdf(table, snakemake.output[0], provenance=for_rule(snakemake))
for label, h, got, met, cut in zip(table.target.values, table.half_width_target.values,
                                   table.half_width_reached.values, table.met.values,
                                   table.cut_by_budget.values):
    state = "met" if met else ("NOT met (cut short by the budget)" if cut else "NOT met")
    print(f"{label}: reached {got:.4g} (target {h:g}): {state}", file=sys.stderr)
