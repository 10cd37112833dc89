# The paper's Figs. 2-5 from the tables.

FIGURE_NAMES = ["fig2_discharged_mass", "fig3_flow_rate_vs_diameter",
                "fig4_normalised_flow_rate", "fig5_large_orifices"]
FIGURES = expand(f"{ROOT}/figures/{{name}}.{{ext}}", name=FIGURE_NAMES, ext=["png", "pdf"])


rule figures:
    input:
        flowrate=rules.flowrate.output[0],
        fits=rules.fits.output[0],
        contrasts=rules.contrasts.output[0],
        discharges=planned_discharges,
    output:
        **{n: report(f"{ROOT}/figures/{n}.png", caption=f"../report/{n}.rst",
                     category="Flow rate") for n in FIGURE_NAMES},
        pdf=expand(f"{ROOT}/figures/{{name}}.pdf", name=FIGURE_NAMES),
    params:
        figures=config.get("figures", {}),
    log:
        f"{ROOT}/logs/figures.log",
    benchmark:
        f"{ROOT}/benchmarks/figures.tsv"
    conda:
        ENV
    script:
        "../scripts/figures.py"
