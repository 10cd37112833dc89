"""Rule figures_cg: coarse-graining tables -> Figs. 6-11 (PNG and PDF).

Figs. 6-9 take every fill (replicate, attribute `seed`) of every f at the map orifice, Fig. 10
every fill at its orifices: the figures draw each f as the mean over its fills."""
import sys

import xarray as xr

from silostudy.plots import fields as figs

sys.stderr = open(snakemake.log[0], "w")
opts = snakemake.params.options
maps = [xr.load_dataset(p) for p in snakemake.input.fields]
means = [xr.load_dataset(p) for p in snakemake.input.orifice]
table = xr.load_dataset(snakemake.input.pressure)
diameters = sorted({m.attrs["orifice_diameter"] for m in means})


def nearest(target):
    return min(diameters, key=lambda d: abs(d - target))


D_map = nearest(opts.get("map_diameter", diameters[len(diameters) // 2]))
maps_D = [m for m in maps if m.attrs["orifice_diameter"] == D_map]
means_D = [m for m in means if m.attrs["orifice_diameter"] == D_map]
out = snakemake.output
figs.fig6_volume_fraction(maps_D, out.fig6_volume_fraction)
figs.fig7_velocity(maps_D, out.fig7_velocity)
figs.fig8_azimuthal_velocity(maps_D, out.fig8_azimuthal_velocity)
figs.fig9_orifice_profiles(means_D, out.fig9_orifice_profiles)
pick = [nearest(d) for d in opts.get("pressure_diameters", [diameters[0], diameters[-1]])]
figs.fig10_kinetic_pressure_maps(
    {d: [m for m in means if m.attrs["orifice_diameter"] == d] for d in sorted(set(pick))},
    out.fig10_kinetic_pressure_maps)
# the grain diameter (the runs' grain_radius) sorts Fig. 11's orifices into small and large
radii = {float(m.attrs["grain_radius"]) for m in means if "grain_radius" in m.attrs}
figs.fig11_kinetic_pressure_vs_f(table, out.fig11_kinetic_pressure_vs_f,
                                 grain_diameter=2.0 * min(radii) if radii else None)
