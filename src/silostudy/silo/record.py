"""Discharged mass M(t) and clogs, recorded as grains cross the orifice plane z = 0."""
from __future__ import annotations

import numpy as np

FLOWING, CLOGGED, EMPTIED, FINISHED = "flowing", "clogged", "emptied", "finished"


class DischargeRecorder:
    """Records M(t) every call; a grain counts as discharged once its centre is below z = 0.

    A clog starts at the time of the last discharge once no grain has left for `clog_time`
    seconds; it ends (is broken) when the next grain leaves.
    """

    def __init__(self, masses: np.ndarray, clog_time: float) -> None:
        self.masses = np.asarray(masses, dtype=np.float64)
        self.total_mass = float(self.masses.sum())
        self.clog_time = clog_time
        self.discharged = np.zeros(len(self.masses), dtype=bool)
        self.times: list[float] = []
        self.mass: list[float] = []
        self.in_silo: list[int] = []
        self.last_exit = 0.0
        self.clog_start: list[float] = []
        self.clog_end: list[float] = []   # NaN while the clog holds
        self.count = 0

    @property
    def clogged(self) -> bool:
        return bool(self.clog_end) and np.isnan(self.clog_end[-1])

    def record(self, t: float, ids: np.ndarray, z: np.ndarray, removed_ids) -> None:
        """Mark grains below z = 0 (present or already removed at the sink) and append M(t)."""
        before = self.count
        below = ids[z < 0.0]
        self.discharged[below] = True
        if len(removed_ids):
            self.discharged[np.asarray(removed_ids, dtype=np.int64)] = True
        self.count = int(self.discharged.sum())
        if self.count > before:
            if self.clogged:
                self.clog_end[-1] = t
            self.last_exit = t
        elif not self.clogged and t - self.last_exit >= self.clog_time and self.count < len(self.masses):
            self.clog_start.append(self.last_exit)
            self.clog_end.append(float("nan"))
        self.times.append(t)
        self.mass.append(float(self.masses[self.discharged].sum()))
        self.in_silo.append(len(self.masses) - self.count)

    @property
    def discharged_fraction(self) -> float:
        return self.mass[-1] / self.total_mass if self.mass else 0.0

    def state(self) -> dict[str, np.ndarray]:
        return {"rec_discharged": self.discharged, "rec_times": np.array(self.times),
                "rec_mass": np.array(self.mass), "rec_in_silo": np.array(self.in_silo),
                "rec_clog_start": np.array(self.clog_start), "rec_clog_end": np.array(self.clog_end),
                "rec_scalars": np.array([self.last_exit, self.count], dtype=np.float64)}

    def restore(self, s: dict[str, np.ndarray]) -> None:
        self.discharged = np.array(s["rec_discharged"], dtype=bool)
        self.times = s["rec_times"].tolist()
        self.mass = s["rec_mass"].tolist()
        self.in_silo = [int(v) for v in s["rec_in_silo"]]
        self.clog_start = s["rec_clog_start"].tolist()
        self.clog_end = s["rec_clog_end"].tolist()
        self.last_exit, count = s["rec_scalars"]
        self.count = int(count)


def clogs_from_counts(t: np.ndarray, left: np.ndarray, clog_time: float, end_index: int,
                      stop_at_clog: bool):
    """The recorder's clogs from a record of how many grains have left by each time (for records
    made elsewhere: the synthetic stand-in, LIGGGHTS): a clog starts at the last exit once no
    grain has left for `clog_time`, ends at the next exit (NaN: it held). With `stop_at_clog`
    (f = 0) the first clog ends the record. Returns (starts, ends, end_index, clogged)."""
    exits = t[1:][np.diff(left) > 0]
    marks = np.concatenate([[0.0], exits])
    gap_after = np.diff(np.concatenate([marks, [t[end_index]]]))
    held = np.nonzero(gap_after >= clog_time - 1e-12)[0]
    starts = marks[held]
    ends = np.concatenate([marks, [np.nan]])[held + 1]
    clogged = False
    if stop_at_clog and len(held):
        k = int(np.searchsorted(t, starts[0] + clog_time - 1e-12))
        if k <= end_index:       # the recorder sees it at the record k (the last one, too)
            end_index, clogged = k, True
            starts, ends = starts[:1], np.array([np.nan])
    keep = starts < t[end_index]
    starts, ends = starts[keep], ends[keep]
    ends = np.where(ends > t[end_index], np.nan, ends)
    return starts, ends, end_index, clogged
