"""Progress lines for long runs: simulated time, particle-steps per second, ETA (to stderr)."""
from __future__ import annotations

import sys
import time


class Progress:
    """Prints at most every `every` seconds of wall time; `update` is cheap to call often."""

    def __init__(self, label: str, t_end: float, every: float = 10.0, stream=None) -> None:
        self.label = label
        self.t_end = t_end
        self.every = every
        self.stream = stream or sys.stderr
        self.start = time.perf_counter()
        self.last = self.start
        self.particle_steps = 0.0

    def add_work(self, particle_steps: float) -> None:
        self.particle_steps += particle_steps

    @property
    def rate(self) -> float:
        """Particle-steps per second of wall time so far."""
        elapsed = time.perf_counter() - self.start
        return self.particle_steps / elapsed if elapsed > 0 else 0.0

    def update(self, t: float, extra: str = "", force: bool = False) -> None:
        now = time.perf_counter()
        if not force and now - self.last < self.every:
            return
        self.last = now
        elapsed = now - self.start
        frac = t / self.t_end if self.t_end > 0 else 1.0
        eta = elapsed * (1.0 - frac) / frac if frac > 0 else float("nan")
        print(f"[{self.label}] t = {t:.4f} / {self.t_end:.4f} s  {self.rate:.3g} particle-steps/s"
              f"  elapsed {elapsed:.0f} s  ETA {eta:.0f} s  {extra}", file=self.stream, flush=True)
