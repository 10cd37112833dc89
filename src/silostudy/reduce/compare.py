"""Findings of several studies side by side: the same claims, each study's statistic, 95%
interval, fills and verdict (the paper's silo beside the reproduce profile).

Each study keeps its own verdict rule (silostudy.reduce.findings); nothing is pooled across
studies, whose physics differ. `scene` names what sets a study apart (Rc/d, N, Y).
"""
from __future__ import annotations

import numpy as np
import xarray as xr

from .summary import cell_text, significant_text

#: the claims a study at the paper's size is built for (the large-orifice ones)
LARGE_ORIFICE_CLAIMS = (3, 6, 7, 8)
_PER_STUDY = ("statistic", "value", "ci95_low", "ci95_high", "n_fills", "interval_method",
              "verdict", "detail", "beyond_accuracy")


def findings_side_by_side(findings: dict[str, xr.Dataset], scenes: dict[str, str],
                          claims=LARGE_ORIFICE_CLAIMS) -> xr.Dataset:
    """One row a claim, one column a study: `findings` maps a study's name to its findings.nc,
    `scenes` the same names to a line saying what the study simulates."""
    names = list(findings)
    claims = [int(c) for c in claims]
    for name, table in findings.items():
        missing = sorted(set(claims) - {int(c) for c in table.claim.values})
        if missing:
            raise ValueError(f"findings of study '{name}' lack claims {missing}")
    rows = {name: table.sel(claim=claims) for name, table in findings.items()}
    data = {}
    for var in _PER_STUDY:
        data[var] = (("claim", "study"),
                     np.stack([rows[n][var].values for n in names], axis=1),
                     dict(rows[names[0]][var].attrs))
    data["claim_text"] = ("claim", rows[names[0]].claim_text.values)
    data["scene"] = ("study", [scenes[n] for n in names])
    return xr.Dataset(data, coords={"claim": ("claim", claims), "study": ("study", names)},
                      attrs={"method": "each study's findings table as it stands; verdicts are "
                                       "each study's own, nothing pooled"})


def side_by_side_markdown(table: xr.Dataset) -> str:
    """The side-by-side table as markdown: a header row of studies (with their scene) and per
    claim each study's value [95%] (fills) and verdict."""
    names = [str(n) for n in table.study.values]
    head = "| claim | " + " | ".join(f"{n}: {s}" for n, s in zip(names, table.scene.values))
    lines = [head + " |", "|---|" + "---|" * len(names)]
    for k in range(table.sizes["claim"]):
        row = table.isel(claim=k)
        cells = []
        for j in range(len(names)):
            r = row.isel(study=j)
            value = significant_text(float(r.value), float(r.ci95_low), float(r.ci95_high))
            flag = ", beyond the accuracy limit" if int(r.beyond_accuracy) else ""
            cells.append(f"{cell_text(r.statistic.values)} = {value} ({int(r.n_fills)} fills{flag}): "
                         f"**{r.verdict.values}**")
        lines.append(f"| {int(row.claim)}. {cell_text(row.claim_text.values)} | "
                     + " | ".join(cells) + " |")
    return "\n".join(lines) + "\n"
