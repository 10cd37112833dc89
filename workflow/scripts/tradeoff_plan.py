"""Checkpoint tradeoff_plan: the pilot's runs -> plan.yaml (replicates per simulation)."""
import sys

import yaml

from silostudy.io import write_text
from silostudy.tradeoff import (bad_rungs, fills_on_disk, fresh_core_seconds, plan_replicates,
                                read_entries, run_values)

sys.stderr = log = open(snakemake.log[0], "w")
p = snakemake.params
levers = p.levers
entries = read_entries(p.runs, levers, p.rung_sim, p.cases, p.seeds, p.root, p.flowrate)
values = run_values(entries, levers, [tuple(c) for c in p.cases], p.seeds)
rung_sim = {(lv, float(v)): p.rung_sim[f"{lv}={float(v):g}"] for lv, spec in levers.items()
            for v in spec["rungs"]}
already = fills_on_disk(p.root, [tuple(r) for r in p.every_run], p.seeds)
plan, need, cost = plan_replicates(values, levers, p.targets, p.replicates["pilot"],
                                   p.replicates["max"], p.replicates["budget_core_hours"], rung_sim,
                                   already)
write_text(yaml.safe_dump({k: int(v) for k, v in plan.items()}), snakemake.output[0])
print(f"replicates needed per lever (Stein, capped at {p.replicates['max']}): {need}", file=log)
print(f"planned per simulation: {plan}", file=log)
budget = p.replicates["budget_core_hours"]
print(f"planned cost {cost / 3600:.3g} of {budget} core-hours"
      + (" (the fills already run exceed the budget: none added)" if cost > budget * 3600 else ""),
      file=log)
fresh = fresh_core_seconds(values, rung_sim, plan)
print(f"the planned fills run afresh: {fresh / 3600:.3g} core-hours, ~{fresh / 7200:.2g} h of wall "
      "time with -j2 (at the mean cost of the runs recorded so far)", file=log)
bad = bad_rungs(values)
for lever, n in need.items():
    rungs = [f"{lever}={float(v):g}" for v in levers[lever]["rungs"]]
    for rung in rungs:
        if rung in bad:
            print(f"rung {rung} went bad (recorded as unstable, no more fills): "
                  f"{values.unstable_cause.sel(rung=rung).item()}", file=log)
    got = min((plan[p.rung_sim[r]] for r in rungs if r not in bad), default=n)
    if got < n:
        print(f"lever {lever}: CUT SHORT by the budget: {got} of the {n} replicates its targets "
              "need", file=log)
