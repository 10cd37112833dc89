"""A finished (or running) study as a user reads it: its tables in one xarray.DataTree, and where
its runs stand.

    import silostudy
    tree = silostudy.open_study("results/default")
    tree["tables/flowrate"].ds.Q                    # every table of tables/ by name
    tree["runs/D36mm/f0.3Hz/r0"].ds.discharged_mass  # every run by (D, f, replicate)
    print(silostudy.study_status("results/default")) # done / running / failed / missing

Runs live under hash-keyed folders (runs/<protocol hash>/{plain,snap}/D<mm>mm_f<Hz>Hz_r<k>/); the
tree addresses them by orifice, frequency and replicate instead, and keeps the folder in each
run's `path` attribute.
"""
from __future__ import annotations

import math
import re
from dataclasses import dataclass, field
from pathlib import Path

import xarray as xr

from .validate import ConfigError

RUN = re.compile(r"D(?P<D>[0-9.]+)mm_f(?P<f>[0-9.]+)Hz_r(?P<r>\d+)$")


def _runs(root: Path, protocol: str = "*"):
    """(D label, f label, replicate, folder) of every run folder of a study (of one protocol
    hash, or all)."""
    for folder in sorted(root.glob(f"runs/{protocol}/*/*")):
        m = RUN.match(folder.name)
        if m and folder.is_dir():
            yield m["D"], m["f"], int(m["r"]), folder


def open_study(path: str | Path) -> xr.DataTree:
    """The study's tables (tables/*.nc) and discharge records, as one DataTree: nodes
    `tables/<name>` and `runs/D<mm>mm/f<Hz>Hz/r<k>` (lazily opened netCDF)."""
    root = Path(path)
    if not (root / "tables").is_dir() and not (root / "runs").is_dir():
        raise ConfigError(f"no study at {root}: expected its tables/ or runs/ folder "
                          "(results/<study>/ of a finished `snakemake` run)")
    nodes: dict[str, xr.Dataset] = {}
    for table in sorted((root / "tables").glob("*.nc")):
        nodes[f"tables/{table.stem}"] = xr.open_dataset(table)
    for D, f, r, folder in _runs(root):
        record = folder / "discharge.nc"
        if record.exists():
            ds = xr.open_dataset(record)
            ds.attrs["path"] = str(folder)
            nodes[f"runs/D{D}mm/f{f}Hz/r{r}"] = ds
    tree = xr.DataTree.from_dict(nodes)
    tree.attrs["study"] = root.name
    return tree


@dataclass
class StudyStatus:
    """Where the runs of a study stand (`silostudy status`)."""

    root: Path
    done: list[str] = field(default_factory=list)
    running: list[str] = field(default_factory=list)
    failed: dict[str, str] = field(default_factory=dict)
    missing: list[str] = field(default_factory=list)
    remaining_core_hours: float = 0.0
    #: runs of a trade study recorded as unstable (a result: the rung went bad), with the cause
    went_bad: dict[str, str] = field(default_factory=dict)
    #: the study's own pace: the seconds the jobs of its finished runs took (their Snakemake
    #: benchmark files: the discharge, its CG and, in a trade study, its share of the fill) per
    #: core-second silostudy.cost estimated for those runs; None when no finished run has a
    #: benchmark file or there is no config to estimate from
    pace: float | None = None
    #: how many finished runs the pace is taken over
    paced_runs: int = 0
    _paced_seconds: float = field(default=0.0, repr=False)
    _paced_estimate: float = field(default=0.0, repr=False)

    def add(self, label: str, state: str, cause: str | None = None) -> None:
        """File one run under its state (`_run_state`)."""
        if state in ("failed", "went_bad"):
            getattr(self, state)[label] = cause
        else:
            getattr(self, state).append(label)

    def __str__(self) -> str:
        lines = [f"study {self.root}: {len(self.done)} done, {len(self.running)} running "
                 f"(checkpoint present), {len(self.failed)} failed, {len(self.missing)} missing"
                 + (f", {len(self.went_bad)} went bad (recorded as unstable)"
                    if self.went_bad else "")]
        lines += [f"  running  {r}" for r in self.running]
        lines += [f"  FAILED   {r}: {why}" for r, why in self.failed.items()]
        lines += [f"  went bad {r}: {why}" for r, why in self.went_bad.items()]
        lines += [f"  missing  {r}" for r in self.missing]
        lines.append(f"estimated remaining: {self.remaining_core_hours:.3g} core-hours "
                     "(silostudy.cost, an upper bound: grains leave)")
        if self.pace is not None:
            hours = self.remaining_core_hours * self.pace
            lines.append(f"at this study's own pace (the jobs of {self.paced_runs} finished runs "
                         f"took {self.pace:.2f}x their estimate, benchmarks/): {hours:.3g} "
                         f"core-hours, ~{hours / 2:.2g} h on two cores")
        return "\n".join(lines)

    def pace_run(self, estimated_seconds: float, discharge: Path,
                 others: list[tuple[Path, float]] = ()) -> None:
        """Count one finished run in the pace: its estimate and the benchmark files of its jobs:
        `discharge` (without it the run is left out) and `others`, (file, share) pairs: its CG
        (share 1), the fill it shares with other runs (its share of the fill's time)."""
        from .io import benchmark_seconds
        own = benchmark_seconds(discharge)
        if math.isnan(own) or estimated_seconds <= 0:
            return
        own += sum(share * s for f, share in others
                   if not math.isnan(s := benchmark_seconds(f)))
        self._paced_seconds += own
        self._paced_estimate += estimated_seconds
        self.paced_runs += 1
        self.pace = self._paced_seconds / self._paced_estimate


def study_status(path: str | Path, config: str | Path | None = None) -> StudyStatus:
    """Done, running (a checkpoint is there), failed (discharge.failed.nc, with its cause) and
    missing runs of a study; with its `config`, the runs it asks for that have no folder yet are
    missing too, and their cost is estimated (silostudy.cost)."""
    from .cost import run_core_seconds
    from .silo.config import load_study
    root = Path(path)
    if (root / "sims").is_dir():
        return trade_status(root, config)
    if config is None and not (root / "runs").is_dir():
        raise ConfigError(f"no sweep runs at {root}: expected its runs/ folder, or the sims/ "
                          "folder of a trade study (a cross-check keeps its runs elsewhere: "
                          "read its table, crosscheck.nc)")
    st = StudyStatus(root)
    expected: set[tuple[str, str, int]] = set()
    per_run = 0.0
    protocol = "*"
    if config is not None:
        study = load_study(config)
        sweep = study.doc.get("sweep", {})
        reps = int(sweep.get("replicates", study.doc.get("precision", {}).get(
            "pilot_replicates", 1)))
        expected = {(f"{D * 1e3:g}", f"{f:g}", r) for D in sweep.get("diameters", [])
                    for f in sweep.get("frequencies", []) for r in range(reps)}
        per_run = run_core_seconds(study.count, study.duration, study.time_step) / 3600.0
        protocol = study.discharge_hash()       # runs of other physics are not this study's
    seen = set()
    bench = root / "benchmarks"
    for D, f, r, folder in _runs(root, protocol):
        seen.add((D, f, r))
        state = _run_state(folder)
        st.add(f"D = {D} mm, f = {f} Hz, replicate {r}", *state)
        if config is not None and state[0] == "done":     # its discharge and its CG
            name = f"{protocol}-D{D}mm_f{f}Hz_r{r}.tsv"
            st.pace_run(per_run * 3600.0, bench / f"discharge-{name}",
                        [(bench / f"cg-{name}", 1.0)])
    for D, f, r in sorted(expected - seen):
        st.missing.append(f"D = {D} mm, f = {f} Hz, replicate {r}")
    st.remaining_core_hours = per_run * (len(st.missing) + len(st.running) + len(st.failed))
    return st


def _run_state(folder: Path) -> tuple[str, str | None]:
    """(state, cause) of one run folder: done, went_bad (its record is the stand-in of a run
    recorded as unstable), failed (discharge.failed.nc), running (a checkpoint) or missing."""
    from .silo.unstable import problem_of
    record = folder / "discharge.nc"
    if record.exists():
        cause = problem_of(record)
        return ("done", None) if cause is None else ("went_bad", cause)
    if (folder / "discharge.failed.nc").exists():
        with xr.open_dataset(folder / "discharge.failed.nc") as failed:
            return "failed", str(failed.attrs.get("failure", "no cause recorded"))
    if (folder / "checkpoint.npz").exists():
        return "running", None
    return "missing", None


TRADE_RUN = re.compile(r"sims/(?P<sim>[^/]+)/(?P<case>D[0-9.]+mm_f[0-9.]+Hz)/seed(?P<seed>\d+)$")


def trade_status(root: Path, config: str | Path | None = None) -> StudyStatus:
    """Where the runs of a trade study (sims/<simulation>/<case>/seed<k>/) stand. With its
    `config` (config/tradeoff.yaml), the runs its plan asks for (plan.yaml once the pilot is
    reduced, the pilot before) that have no record yet are missing, and the missing, running
    and failed ones are costed from each simulation's settings (silostudy.cost)."""
    from .cost import run_core_seconds
    from .silo.config import case_label, study_from_dict
    from .tradeoff import simulations
    from .validate import read_yaml
    state: dict[tuple[str, str, int], tuple[str, str | None]] = {}
    for folder in root.glob("sims/*/*/seed*"):
        m = TRADE_RUN.search(folder.relative_to(root).as_posix())
        if m and folder.is_dir():
            state[(m["sim"], m["case"], int(m["seed"]))] = _run_state(folder)
    per_run: dict[str, float] = {}
    if config is not None:
        doc = read_yaml(config)
        if "levers" not in doc or "base" not in doc:
            raise ConfigError(f"{config} is not a trade-study config (keys 'base' and 'levers')")
        sims, _ = simulations(doc["base"], doc["levers"])
        seeds = doc["base"]["fill"]["seeds"]
        plan_file = root / "plan.yaml"
        plan = (read_yaml(plan_file) if plan_file.exists()
                else {sim: int(doc["replicates"]["pilot"]) for sim in sims})
        cases = [case_label(float(D), float(f)) for D, f in doc["cases"]]
        for sim, n in plan.items():
            for case in cases:
                for seed in seeds[:int(n)]:
                    state.setdefault((sim, case, int(seed)), ("missing", None))
        per_run = {sim: run_core_seconds(study.count, study.duration, study.time_step) / 3600.0
                   for sim, study in ((s, study_from_dict(dict(d))) for s, d in sims.items())}
    st = StudyStatus(root)
    bench = root / "benchmarks"
    for (sim, case, seed), (what, cause) in sorted(state.items()):
        st.add(f"{sim}, {case}, seed {seed}", what, cause)
        if what in ("missing", "running", "failed"):
            st.remaining_core_hours += per_run.get(sim, 0.0)
        elif sim in per_run:      # done or went bad: its discharge, CG and a share of its fill
            cgs = [(f, 1.0) for f in bench.glob(f"cg-{sim}-w*-{case}-seed{seed}.tsv")]
            st.pace_run(per_run[sim] * 3600.0, bench / f"discharge-{sim}-{case}-seed{seed}.tsv",
                        [(bench / f"fill-{sim}-seed{seed}.tsv", 1.0 / len(cases))] + cgs)
    return st
