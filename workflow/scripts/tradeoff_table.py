"""Rule tradeoff_table: every rung's runs -> tradeoff.nc, the per-run values, the error-versus-cost
figure, certified.nc and the profile table (markdown)."""
import sys

from silostudy.io import write_netcdf, write_text
from silostudy.provenance import for_rule
from silostudy.plots.tradeoff import error_vs_cost
from silostudy.tradeoff import certified_table, profile_table, read_entries, run_values, tradeoff_table

sys.stderr = open(snakemake.log[0], "w")
p = snakemake.params
entries = read_entries(p.runs, p.levers, p.rung_sim, p.cases, p.seeds, p.root, p.flowrate)
values = run_values(entries, p.levers, [tuple(c) for c in p.cases], p.seeds)
table = tradeoff_table(values, p.levers, {f"{q} {c}": h for q, per in p.targets.items()
                                          for c, h in per.items()})
certified = certified_table(table)
prov = for_rule(snakemake)   # the inputs' hashes, once
write_netcdf(values, snakemake.output.values, provenance=prov)
write_netcdf(table, snakemake.output.table, provenance=prov)
write_netcdf(certified, snakemake.output.certified, provenance=prov)
error_vs_cost(table, snakemake.output.figure)
write_text(profile_table(certified) + "\n", snakemake.output.profiles)
print(table, file=sys.stderr)
