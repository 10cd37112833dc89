"""A netCDF table as a small self-contained HTML page (for the Snakemake report).

Variables over (D, f) become one grid each (rows D in mm, columns f in Hz); variables over f alone,
or scalars, become one table with the variables as columns. A variable `X_ci95` or `X_stderr` is
shown with X as "value ± error". Units from the `units` attributes; global attributes listed below.
"""
from __future__ import annotations

import html
from pathlib import Path

import numpy as np
import xarray as xr

from ..io import write_text

ERRORS = ("_ci95", "_stderr")
STYLE = ("body{font-family:sans-serif;font-size:13px;margin:1em}"
         "table{border-collapse:collapse;margin:0.5em 0 1.5em}"
         "td,th{border:1px solid #bbb;padding:3px 8px;text-align:right}"
         "th{background:#eee}caption{text-align:left;font-weight:bold;padding:4px 0}")


def _fmt(value, error=None) -> str:
    if isinstance(value, (str, np.str_)):
        return html.escape(str(value))
    v = float(value)
    if not np.isfinite(v):
        return "–"
    text = f"{v:.4g}"
    if error is not None and np.isfinite(float(error)):
        text += f" ± {float(error):.2g}"
    return text


def _axis(da: xr.DataArray) -> list[str]:
    """Coordinate labels: D in mm, f in Hz, anything else as is."""
    if da.name == "D":
        return [f"{v * 1e3:g} mm" for v in da.values]
    if da.name in ("f", "f_ref"):
        return [f"{v:g} Hz" for v in da.values]
    return [str(v) for v in da.values]


def _label(ds: xr.Dataset, name: str) -> str:
    a = ds[name].attrs
    units = a.get("units")
    text = name + (f" ({units})" if units and units != "1" else "")
    if a.get("long_name"):
        text += f": {a['long_name']}"
    return html.escape(text)


def _error_of(ds: xr.Dataset, name: str):
    for suffix in ERRORS:
        if name + suffix in ds:
            return ds[name + suffix]
    return None


def _head(title: str) -> str:
    return (f"<!DOCTYPE html><html><head><meta charset='utf-8'><title>{html.escape(title)}"
            f"</title><style>{STYLE}</style></head><body><h2>{html.escape(title)}</h2>")


def _grid(ds: xr.Dataset, da: xr.DataArray, err, caption: str) -> str:
    """A 2-D variable as a table: rows its first dimension, columns its second."""
    rows, cols = da.dims
    parts = [f"<table><caption>{caption}</caption><tr><th>{rows} \\ {cols}</th>"]
    parts += [f"<th>{c}</th>" for c in _axis(ds[cols])]
    parts.append("</tr>")
    for i, r in enumerate(_axis(ds[rows])):
        cells = [_fmt(da.values[i, j], None if err is None else err.values[i, j])
                 for j in range(da.shape[1])]
        parts.append(f"<tr><th>{r}</th>" + "".join(f"<td>{c}</td>" for c in cells) + "</tr>")
    parts.append("</table>")
    return "".join(parts)


VERDICT_COLOUR = {"reproduced": "#cfe8cf", "contradicted": "#f4cccc", "not resolved": "#eeeeee"}


def findings_html(ds: xr.Dataset, title: str = "findings") -> str:
    """tables/findings.nc as a page: one row per claim, the verdict coloured."""
    parts = [_head(title), "<table><tr>"]
    heads = ("claim", "verdict", "statistic", "value [95% interval]", "fills", "interval",
             "rule", "detail")
    parts += [f"<th>{h}</th>" for h in heads]
    parts.append("</tr>")
    for k in range(ds.sizes["claim"]):
        r = ds.isel(claim=k)
        verdict = str(r.verdict.values)
        value = float(r.value)
        interval = (f"{value:.4g} [{float(r.ci95_low):.4g}, {float(r.ci95_high):.4g}]"
                    if np.isfinite(value) else "–")
        flag = " (rests on a run beyond the accuracy limit)" if int(r.beyond_accuracy) else ""
        cells = [f"{int(r.claim)}. {html.escape(str(r.claim_text.values))}",
                 f"<b>{html.escape(verdict)}</b>{html.escape(flag)}",
                 html.escape(str(r.statistic.values)), interval, str(int(r.n_fills)),
                 html.escape(str(r.interval_method.values)), html.escape(str(r.rule.values)),
                 html.escape(str(r.detail.values)).replace("; ", "<br>")]
        colour = VERDICT_COLOUR.get(verdict, "#ffffff")
        parts.append(f"<tr style='background:{colour}'>" + "".join(
            f"<td style='text-align:left;vertical-align:top'>{c}</td>" for c in cells) + "</tr>")
    parts.append("</table>")
    parts += [f"<p>{html.escape(str(k))}: {html.escape(str(v))}</p>" for k, v in ds.attrs.items()]
    parts.append("</body></html>")
    return "".join(parts)


def dataset_html(ds: xr.Dataset, title: str) -> str:
    """The whole dataset as an HTML page."""
    # 3-D variables become one grid per value of their lead axis: the axis besides (D, f)
    # (f_ref, replicate), or else the shortest one (the tolerance of certified.nc); matrices per
    # value (a covariance over (param, param2)) stay in the netCDF file
    shown = [n for n in ds.data_vars if not n.endswith(ERRORS) and ds[n].ndim <= 3
             and not (ds[n].ndim == 3 and ds[n].dims[2] == ds[n].dims[1] + "2")]
    parts = [_head(title)]
    for name in [n for n in shown if ds[n].ndim >= 2]:
        da, err = ds[name], _error_of(ds, name)
        if da.ndim == 2:
            parts.append(_grid(ds, da, err, _label(ds, name)))
            continue
        if {"D", "f"} <= set(da.dims):
            lead = next(d for d in da.dims if d not in ("D", "f"))
            order = (lead, "D", "f")
        else:
            lead = min(da.dims, key=lambda d: da.sizes[d])
            order = (lead,) + tuple(d for d in da.dims if d != lead)
        da = da.transpose(*order)
        err = None if err is None else err.transpose(*order)
        for k, value in enumerate(_axis(ds[lead])):
            parts.append(_grid(ds, da[k], None if err is None else err[k],
                               f"{_label(ds, name)} at {lead} = {html.escape(value)}"))
    for dim in sorted({ds[n].dims[0] for n in shown if ds[n].ndim == 1}):
        names = [n for n in shown if ds[n].dims == (dim,)]
        parts.append(f"<table><caption>per {dim}</caption><tr><th>{dim}</th>")
        parts += [f"<th>{_label(ds, n)}</th>" for n in names]
        parts.append("</tr>")
        for i, r in enumerate(_axis(ds[dim])):
            cells = [_fmt(ds[n].values[i], None if _error_of(ds, n) is None
                          else _error_of(ds, n).values[i]) for n in names]
            parts.append(f"<tr><th>{r}</th>" + "".join(f"<td>{c}</td>" for c in cells) + "</tr>")
        parts.append("</table>")
    scalars = [n for n in shown if ds[n].ndim == 0]
    if scalars:
        parts.append("<table><caption>scalars</caption>")
        for n in scalars:
            err = _error_of(ds, n)
            parts.append(f"<tr><th>{_label(ds, n)}</th><td>"
                         f"{_fmt(ds[n].values, None if err is None else err.values)}</td></tr>")
        parts.append("</table>")
    if ds.attrs:
        parts.append("<table><caption>attributes</caption>")
        parts += [f"<tr><th>{html.escape(str(k))}</th><td style='text-align:left'>"
                  f"{html.escape(str(v))}</td></tr>" for k, v in ds.attrs.items()]
        parts.append("</table>")
    parts.append("</body></html>")
    return "".join(parts)


def write_table_html(table: str | Path, out: str | Path) -> Path:
    """Render the netCDF `table` into the HTML file `out` (written atomically)."""
    ds = xr.load_dataset(table)
    render = findings_html if "verdict" in ds else dataset_html
    return write_text(render(ds, Path(table).stem), out)
