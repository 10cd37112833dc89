"""Rule tradeoff_table: every rung's records -> tradeoff.nc and the error-versus-cost figure."""
import sys
from pathlib import Path

import pandas as pd
import xarray as xr

from silostudy.io import write_netcdf
from silostudy.plots.tradeoff import error_vs_cost
from silostudy.reduce.flowrate import run_flow_rate
from silostudy.reduce.intervals import FlowingRule
from silostudy.silo.config import study_from_dict
from silostudy.tradeoff import tradeoff_table
from silostudy.validate import read_yaml

sys.stderr = open(snakemake.log[0], "w")
p = snakemake.params
rule = FlowingRule.of(p.flowrate)
entries = []
for (lever, value, case), sim, dpath, opath, ppath in zip(
        p.rungs, p.sims, snakemake.input.discharges, snakemake.input.orifices,
        snakemake.input.pressures):
    dis = xr.load_dataset(dpath)
    est = run_flow_rate(dis, rule)[0]
    bench = Path(p.root) / "benchmarks" / f"discharge-{sim}-{case}.tsv"
    wall = float(pd.read_csv(bench, sep="\t")["s"].iloc[0]) if bench.exists() else float("nan")
    study = study_from_dict(read_yaml(Path(dpath).parents[1] / "study.yaml"))
    entries.append({"lever": lever, "value": value, "case": case, "discharge": dis,
                    "flow": {"Q": est.value, "Q_ci95": est.half_width},
                    "orifice": xr.load_dataset(opath),
                    "pressure": xr.load_dataset(ppath), "wall_time": wall,
                    "dt_over_tc": study.time_step / study.collision_time()})
table = tradeoff_table(entries, p.levers)
write_netcdf(table, snakemake.output.table)
error_vs_cost(table, snakemake.output.figure)
print(table, file=sys.stderr)
