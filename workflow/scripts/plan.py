"""Checkpoint plan: the pilot's records and benchmark files -> replicates.yaml, plan.nc."""
import sys

import xarray as xr
import yaml

from silostudy.io import core_seconds, write_netcdf, write_text
from silostudy.provenance import for_rule
from silostudy.plan import Precision, make_plan, replicates_of
from silostudy.reduce.cgfields import kinetic_pressure_table
from silostudy.reduce.flowrate import flowrate_table
from silostudy.reduce.intervals import FlowingRule

sys.stderr = log = open(snakemake.log[0], "w")
p = snakemake.params
i = snakemake.input
precision = Precision.of(p.precision, p.replicates)
runs = [xr.load_dataset(path) for path in i.discharges]
flow = flowrate_table(runs, FlowingRule.of(p.flowrate))
fields = kinetic_pressure_table([xr.load_dataset(path) for path in i.fields]) if i.fields else None
# core-seconds per run from the pilot's own benchmark files
costs = {}
for run, path in zip(runs, p.benchmarks):
    key = (float(run.attrs["orifice_diameter"]), float(run.attrs["rotation_frequency"]))
    costs.setdefault(key, []).append(core_seconds(path, p.threads))
run_cost = {k: sum(v) / len(v) for k, v in costs.items()}
fill_costs = [core_seconds(path, p.threads) for path in p.fill_benchmarks]
spent = sum(sum(v) for v in costs.values()) + sum(fill_costs)
plan = make_plan(precision, flow, fields, run_cost, sum(fill_costs) / len(fill_costs),
                 sorted({float(f) for f in flow.f.values}), spent)
replicates = replicates_of(plan, list(flow.D.values), precision.pilot_replicates)
labels = {f"{D * 1e3:g}": n for D, n in replicates.items()}
write_netcdf(plan, snakemake.output.plan, provenance=for_rule(snakemake))
write_text(yaml.safe_dump({D: labels[D] for D, _ in p.cells}), snakemake.output.replicates)
print(f"pilot: {precision.pilot_replicates} fills, {spent / 3600:.3g} core-hours; planned in all "
      f"{plan.attrs['planned_cost_core_hours']:.3g} of {precision.budget_core_hours:g} core-hours",
      file=log)
for label, s, need, got, cut in zip(plan.target.values, plan.pilot_sd.values,
                                    plan.replicates_needed.values, plan.replicates_planned.values,
                                    plan.cut_by_budget.values):
    print(f"{label}: pilot sd {s:.3g}, Stein total {need}, planned {got}"
          + ("  CUT SHORT by the budget or max_replicates" if cut else ""), file=log)
print("replicates per orifice (mm):", labels, file=log)
