# The paper's Figs. 6-11 from the coarse-graining tables (only when snapshot runs are declared).

CG_FIGURE_NAMES = ["fig6_volume_fraction", "fig7_velocity", "fig8_azimuthal_velocity",
                   "fig9_orifice_profiles", "fig10_kinetic_pressure_maps",
                   "fig11_kinetic_pressure_vs_f"]
CG_FIGURES = (expand(f"{ROOT}/figures/{{name}}.{{ext}}", name=CG_FIGURE_NAMES, ext=["png", "pdf"])
              if HAS_FIELDS else [])


rule figures_cg:
    input:
        fields=lambda wc: [f"{d}/cg_fields.nc" for d in planned_cg_dirs()],
        orifice=lambda wc: [f"{d}/cg_orifice.nc" for d in planned_cg_dirs()],
        pressure=rules.kinetic_pressure.output[0],
    output:
        **{n: report(f"{ROOT}/figures/{n}.png", caption=f"../report/{n}.rst",
                     category="Coarse-grained fields") for n in CG_FIGURE_NAMES},
        pdf=expand(f"{ROOT}/figures/{{name}}.pdf", name=CG_FIGURE_NAMES),
    params:
        options=config.get("coarse_graining", {}),
    log:
        f"{ROOT}/logs/figures_cg.log",
    benchmark:
        f"{ROOT}/benchmarks/figures_cg.tsv"
    conda:
        ENV
    script:
        "../scripts/figures_cg.py"
