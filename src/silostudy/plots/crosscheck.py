"""The cross-check figure: Q of both codes, their paired ratio, and the conventions' effects."""
from __future__ import annotations

import numpy as np
import xarray as xr

from .style import note, plt, save


def _f_axis(ax, freqs) -> float:
    """Ticks at the frequencies run, margins of 0.1 Hz; returns the offset between series (Hz)."""
    freqs = np.asarray(freqs, dtype=float)
    ax.set_xticks(freqs)
    ax.set_xlim(freqs.min() - 0.1, freqs.max() + 0.1)
    ax.set_xlabel("rotation frequency f (Hz)")
    return 0.012 * max(float(np.ptp(freqs)) + 0.2, 0.2)


def crosscheck_figure(table: xr.Dataset, sens: xr.Dataset, path, d: float = 5.8e-3):
    """Three panels: Q per code (95% between fills); the ratio paired by fill; each convention's
    effect on Q at the sensitivity case, against the gap to LIGGGHTS there (the shaded band: the
    effect a convention would need to close it)."""
    fig, (a, b, c) = plt.subplots(1, 3, figsize=(15, 4.4))
    shift_a, shift_b = _f_axis(a, table.f.values), _f_axis(b, table.f.values)
    for i, D in enumerate(table.D.values):
        for k, (code, marker) in enumerate((("silostudy", "o"), ("liggghts", "s"))):
            q = table.Q.sel(D=D, code=code)
            e = table.Q_ci95.sel(D=D, code=code)
            a.errorbar(table.f + shift_a * (2 * k - 1), 1e3 * q, yerr=1e3 * e, fmt=marker + "-",
                       capsize=3, color=f"C{i}", mfc="w" if code == "liggghts" else None,
                       label=f"{'LIGGGHTS' if code == 'liggghts' else code}, "
                             f"D = {D * 1e3:g} mm ({D / d:.2f} d)")
            if "clogs_for_good" in table:
                # clogged for good in most fills: no Q (marked at 0)
                fs = table.f.values[table.clogs_for_good.sel(D=D, code=code).values == 1]
                a.plot(fs + shift_a * (2 * k - 1), np.zeros(len(fs)), "x", color=f"C{i}", ms=8,
                       mew=2)
        r = table.ratio.sel(D=D)
        b.errorbar(table.f + shift_b * (i - 0.5 * (table.sizes["D"] - 1)), 100 * r,
                   yerr=100 * table.ratio_ci95.sel(D=D), fmt="o-", capsize=3, color=f"C{i}",
                   label=f"D = {D * 1e3:g} mm ({D / d:.2f} d)")
    if "clogs_for_good" in table and bool(table.clogs_for_good.any()):
        a.plot([], [], "x", color="0.3", ms=8, mew=2, label="clogged for good in most fills")
    a.set_ylabel("flow rate Q (g/s)")
    a.set_title("Q per code (95% between fills)", fontsize=9)
    a.legend(fontsize=7)
    b.axhline(0, color="0.5", lw=0.8)
    b.set_ylabel("Q(silostudy) / Q(LIGGGHTS) - 1 (%)")
    b.set_title("ratio, paired by fill (95%)", fontsize=9)
    b.legend(fontsize=7)
    names = list(sens.variant.values)
    c.set_title(f"conventions, one at a time ({sens.attrs.get('case', '')}; paired, 95%)",
                fontsize=9)
    c.set_xlabel("Q(variant) / Q(silostudy baseline) - 1 (%)")
    if not names:
        note(c, "no sensitivity variants in this config")
        c.set_xticks([])
        c.set_yticks([])
    else:
        y = np.arange(len(names))
        c.errorbar(100 * sens.effect, y, xerr=100 * sens.effect_ci95, fmt="o", capsize=3,
                   color="k", label="effect of the switch")
        c.axvline(0, color="0.5", lw=0.8)
        c.set_yticks(y, [n.replace("_", " ") for n in names], fontsize=8)
        gap, half = sens.attrs.get("baseline_gap"), sens.attrs.get("baseline_gap_ci95")
        if gap is not None and np.isfinite(gap):
            # Q_var / Q_base - 1 that would bring the baseline onto LIGGGHTS: 1 / (1 + gap) - 1
            lo, mid, hi = (1.0 / (1.0 + g) - 1.0 for g in (gap + half, gap, gap - half))
            c.axvspan(100 * lo, 100 * hi, color="C1", alpha=0.25,
                      label=f"needed to reach LIGGGHTS: {100 * mid:+.1f}% "
                            f"[{100 * lo:+.1f}, {100 * hi:+.1f}]")
        c.legend(fontsize=7, loc="upper center", bbox_to_anchor=(0.5, -0.16), ncol=2)
        c.set_ylim(-0.7, len(names) - 0.3)
    fig.suptitle("Validation against LIGGGHTS 3.8: the same scene and fills")
    fig.tight_layout()
    return save(fig, path)
