"""silostudy.reduce.html: netCDF tables as HTML pages for the report."""
import re

import numpy as np
import xarray as xr

from silostudy.reduce.html import dataset_html, write_table_html


def table():
    D, f = np.array([0.0145, 0.02]), np.array([0.0, 0.3])
    Q = np.array([[np.nan, 0.007082], [0.1383, 0.1397]])
    return xr.Dataset(
        {"Q": (("D", "f"), Q, {"units": "kg s-1", "long_name": "mean flow rate"}),
         "Q_ci95": (("D", "f"), 0.05 * Q, {"units": "kg s-1"}),
         "C": (("f",), [1760.0, 1850.0], {"units": "kg s-1 m-5/2"}),
         "C_stderr": (("f",), [12.0, 15.0]),
         "fit_status": (("f",), ["underdetermined", "ok"]),
         "Dmin_at_f0": ((), 0.0122, {"units": "m"}),
         "covariance": (("f", "param", "param2"), np.zeros((2, 3, 3)))},
        coords={"D": ("D", D, {"units": "m"}), "f": ("f", f, {"units": "Hz"})},
        attrs={"method": "batch means"})


def cells(html, caption):
    """The rows of the table with this caption, as lists of cell texts."""
    block = html.split(f"<caption>{caption}</caption>", 1)[1].split("</table>", 1)[0]
    return [re.findall(r"<t[hd][^>]*>(.*?)</t[hd]>", row) for row in block.split("</tr>")[:-1]]


def test_grid_over_d_and_f_with_units_and_intervals():
    rows = cells(dataset_html(table(), "flowrate"), "Q (kg s-1): mean flow rate")
    assert rows[0] == ["D \\ f", "0 Hz", "0.3 Hz"]
    assert rows[1] == ["14.5 mm", "–", "0.007082 ± 0.00035"]
    assert rows[2][0] == "20 mm" and rows[2][1] == "0.1383 ± 0.0069"


def test_per_f_values_scalars_and_attributes():
    html = dataset_html(table(), "fits")
    rows = cells(html, "per f")
    assert rows[0] == ["f", "C (kg s-1 m-5/2)", "fit_status"]
    assert rows[1] == ["0 Hz", "1760 ± 12", "underdetermined"]
    assert "Dmin_at_f0 (m)</th><td>0.0122</td>" in html
    assert "batch means" in html
    assert "covariance" not in html      # matrices per f stay in the netCDF file
    assert "Q_ci95" not in html          # shown as the ± of Q, not as its own table


def test_write_is_atomic_and_reads_the_netcdf(tmp_path):
    table().to_netcdf(tmp_path / "flowrate.nc")
    out = write_table_html(tmp_path / "flowrate.nc", tmp_path / "flowrate.html")
    assert out.read_text().startswith("<!DOCTYPE html>") and "<h2>flowrate</h2>" in out.read_text()
    assert not list(tmp_path.glob("*.partial"))


def test_contrasts_over_f_ref_become_one_grid_each():
    ds = table()
    c = np.stack([ds.Q.values / ds.Q.values[:, 1:2] - 1, ds.Q.values / ds.Q.values[:, :1] - 1])
    ds["Q_contrast"] = (("f_ref", "D", "f"), c, {"units": "1"})
    ds["Q_contrast_ci95"] = (("f_ref", "D", "f"), np.full(c.shape, 0.01), {"units": "1"})
    ds = ds.assign_coords(f_ref=("f_ref", [0.3, 0.0]))
    html = dataset_html(ds, "contrasts")
    rows = cells(html, "Q_contrast at f_ref = 0.3 Hz")
    assert rows[2] == ["20 mm", "-0.01002 ± 0.01", "0 ± 0.01"]
    assert "Q_contrast at f_ref = 0 Hz</caption>" in html


def test_a_3d_table_without_d_and_f_gets_one_grid_per_value_of_its_shortest_axis():
    ds = xr.Dataset({"cheapest_rung": (("quantity", "lever", "within"),
                                       np.array([[["a", "b"]] * 3] * 3))},
                    coords={"quantity": ["Q", "p_k", "phi"], "lever": ["Y", "dt", "size"],
                            "within": ("within", [0.01, 0.05], {"units": "1"})})
    html = dataset_html(ds, "certified")
    rows = cells(html, "cheapest_rung at within = 0.01")
    assert rows[0] == ["quantity \\ lever", "Y", "dt", "size"]
    assert rows[1] == ["Q", "a", "a", "a"]
    assert cells(html, "cheapest_rung at within = 0.05")[2] == ["p_k", "b", "b", "b"]
