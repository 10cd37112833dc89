"""Axisymmetric coarse-graining of one frame, and its time average over many (freud/MDAnalysis style).

    cg = AxisymmetricCG(Grid.uniform(...), width=r_grain, grain_density=2655.0)
    cg.compute(pos, vel, mass, contacts)        # one frame; returns self
    cg.volume_fraction, cg.velocity, cg.kinetic_pressure, ...   # results as properties

    avg = TimeAverage(cg)                       # prepare
    for frame in frames: avg.add(*frame)        # per frame
    avg.conclude()                              # means (and per-frame values kept for CIs)

Fields are SI: density kg/m^3, momentum kg m^-2 s^-1, velocity m/s, stresses Pa. See cg.rings for
the components and the sign conventions. The kinetic pressure is reported as
p_k = -Tr(sigma_k) = sum m |v'|^2 phi >= 0: the paper writes p_k = Tr(sigma_k) with its Eq. (6),
whose minus sign makes that trace negative; we keep the magnitude (no factor 1/3) everywhere.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .kernel import gaussian_norm
from .rings import GL_T, GL_W, contact_stress, grain_sums

#: components of the 9-vector tensors, in storage order
TENSOR = ("rr", "rt", "rz", "tr", "tt", "tz", "zr", "zt", "zz")


@dataclass(frozen=True)
class Grid:
    """Ring nodes: radii r (m) and heights z (m), both increasing."""

    r: np.ndarray
    z: np.ndarray

    @classmethod
    def uniform(cls, r_max: float, z_min: float, z_max: float, nr: int, nz: int) -> "Grid":
        """nr radii at cell centres of (0, r_max]; nz heights from z_min to z_max inclusive."""
        dr = r_max / nr
        return cls(r=(np.arange(nr) + 0.5) * dr, z=np.linspace(z_min, z_max, nz))

    @property
    def shape(self) -> tuple[int, int]:
        return (len(self.r), len(self.z))


class AxisymmetricCG:
    """Coarse-grained fields of one frame on a Grid (truncated Gaussian of `width`, `cutoff`)."""

    def __init__(self, grid: Grid, width: float, cutoff: float | None = None,
                 grain_density: float = 2655.0) -> None:
        self.grid = grid
        self.width = float(width)
        self.cutoff = float(cutoff) if cutoff is not None else 3.0 * self.width
        self.norm = gaussian_norm(self.width, self.cutoff)
        self.grain_density = grain_density
        self._f: dict[str, np.ndarray] = {}

    def compute(self, pos, vel, mass, contacts=None) -> "AxisymmetricCG":
        """Fields of one frame; `contacts` = (start, end, force) arrays for the contact stress."""
        g = self.grid
        nr, nz = g.shape
        rho = np.zeros((nr, nz))
        mom = np.zeros((nr, nz, 3))
        args = (g.r, g.z, self.width, self.cutoff, self.norm, GL_T, GL_W)
        pos = np.ascontiguousarray(pos, dtype=np.float64)
        vel = np.ascontiguousarray(vel, dtype=np.float64)
        mass = np.ascontiguousarray(np.broadcast_to(mass, (len(pos),)), dtype=np.float64)
        sk = np.zeros((nr, nz, 9))
        grain_sums(pos, vel, mass, *args, False, mom, rho, mom, sk)
        with np.errstate(invalid="ignore", divide="ignore"):
            V = np.where(rho[..., None] > 0, mom / rho[..., None], 0.0)
        grain_sums(pos, vel, mass, *args, True, V, rho, mom, sk)
        f = {"density": rho, "momentum": mom, "velocity": V, "kinetic_stress": sk}
        if contacts is not None:
            start, end, force = (np.ascontiguousarray(a, dtype=np.float64) for a in contacts)
            sc = np.zeros((nr, nz, 9))
            contact_stress(start, end, force, *args, sc)
            f["contact_stress"] = sc
        self._f = f
        return self

    # results -------------------------------------------------------------------------------
    def _get(self, name: str) -> np.ndarray:
        if name not in self._f:
            missing = ("compute(pos, vel, mass, contacts)" if name == "contact_stress" and self._f
                       else "compute(pos, vel, mass)")
            raise RuntimeError(f"AxisymmetricCG.{name} is read before {missing} was called")
        return self._f[name]

    @property
    def density(self) -> np.ndarray:
        return self._get("density")

    @property
    def volume_fraction(self) -> np.ndarray:
        return self._get("density") / self.grain_density

    @property
    def momentum(self) -> np.ndarray:
        """(r, z, 3): P_r, P_theta, P_z."""
        return self._get("momentum")

    @property
    def velocity(self) -> np.ndarray:
        """(r, z, 3): V_r, V_theta, V_z (0 where there is no mass)."""
        return self._get("velocity")

    @property
    def kinetic_stress(self) -> np.ndarray:
        return self._get("kinetic_stress")

    @property
    def contact_stress(self) -> np.ndarray:
        return self._get("contact_stress")

    @property
    def kinetic_pressure(self) -> np.ndarray:
        """p_k = -Tr(sigma_k) (Pa, >= 0)."""
        sk = self._get("kinetic_stress")
        return -(sk[..., 0] + sk[..., 4] + sk[..., 8])

    def fields(self) -> dict[str, np.ndarray]:
        """All fields of the frame (the arrays, not copies)."""
        self._get("density")
        out = dict(self._f)
        out["volume_fraction"] = self.volume_fraction
        out["kinetic_pressure"] = self.kinetic_pressure
        return out


class TimeAverage:
    """Time average of an AxisymmetricCG's fields over frames (prepare / add / conclude)."""

    def __init__(self, cg: AxisymmetricCG) -> None:
        self.cg = cg
        self.n = 0
        self._sum: dict[str, np.ndarray] = {}
        self.frames: list[dict[str, np.ndarray]] = []
        self.keep = ("kinetic_pressure",)

    def add(self, pos, vel, mass, contacts=None) -> "TimeAverage":
        fields = self.cg.compute(pos, vel, mass, contacts).fields()
        for k, v in fields.items():
            self._sum[k] = self._sum.get(k, 0.0) + v
        self.frames.append({k: fields[k].copy() for k in self.keep})
        self.n += 1
        return self

    @property
    def mean(self) -> dict[str, np.ndarray]:
        """The time-averaged fields (after conclude())."""
        if "mean" not in self.__dict__:
            step = "add(pos, vel, mass) for each frame, then conclude()" if self.n == 0 \
                else "conclude()"
            raise RuntimeError(f"TimeAverage.mean is read before {step} was called")
        return self.__dict__["mean"]

    def conclude(self) -> dict[str, np.ndarray]:
        """Mean of every field over the frames added (velocity recomputed as <P> / <rho>)."""
        if self.n == 0:
            return {}
        mean = {k: v / self.n for k, v in self._sum.items()}
        rho = mean["density"]
        with np.errstate(invalid="ignore", divide="ignore"):
            mean["velocity"] = np.where(rho[..., None] > 0, mean["momentum"] / rho[..., None], 0.0)
        self.__dict__["mean"] = mean
        return mean
