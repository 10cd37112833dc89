"""The cross-check figure: Q of both codes, their paired ratio, and the conventions' effects."""
from __future__ import annotations

import numpy as np
import xarray as xr

from .style import plt, save


def crosscheck_figure(table: xr.Dataset, sens: xr.Dataset, path):
    d = 5.8e-3
    fig, (a, b, c) = plt.subplots(1, 3, figsize=(15, 4.2))
    for i, D in enumerate(table.D.values):
        for k, (code, marker) in enumerate((("silostudy", "o"), ("liggghts", "s"))):
            q = table.Q.sel(D=D, code=code)
            e = table.Q_ci95.sel(D=D, code=code)
            a.errorbar(table.f + 0.015 * (2 * k - 1), 1e3 * q, yerr=1e3 * e, fmt=marker + "-",
                       capsize=3, color=f"C{i}", mfc="w" if code == "liggghts" else None,
                       label=f"{code}, D = {D * 1e3:g} mm ({D / d:.2f} d)")
        r = table.ratio.sel(D=D)
        b.errorbar(table.f + 0.01 * i, 100 * r, yerr=100 * table.ratio_ci95.sel(D=D), fmt="o-",
                   capsize=3, color=f"C{i}", label=f"D = {D * 1e3:g} mm")
    a.set_xlabel("rotation frequency f (Hz)")
    a.set_ylabel("flow rate Q (g/s)")
    a.set_title("Q per code (95% between fills)", fontsize=9)
    a.legend(fontsize=7)
    b.axhline(0, color="0.5", lw=0.8)
    b.set_xlabel("rotation frequency f (Hz)")
    b.set_ylabel("Q(silostudy) / Q(LIGGGHTS) - 1 (%)")
    b.set_title("ratio, paired by fill (95%)", fontsize=9)
    b.legend(fontsize=7)
    names = list(sens.variant.values)
    y = np.arange(len(names))
    c.errorbar(100 * sens.effect, y, xerr=100 * sens.effect_ci95, fmt="o", capsize=3, color="k")
    c.axvline(0, color="0.5", lw=0.8)
    c.set_yticks(y, [n.replace("_", " ") for n in names], fontsize=8)
    c.set_xlabel("Q(variant) / Q(silostudy baseline) - 1 (%)")
    c.set_title(f"conventions, one at a time ({sens.attrs.get('case', '')}; paired, 95%)",
                fontsize=9)
    fig.suptitle("Validation against LIGGGHTS 3.8: the same scene and fills")
    return save(fig, path)
