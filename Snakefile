# silostudy: the (D, f) sweep of silo discharges with a rotating bottom.
#   snakemake -j2                                   default study (config/config.yaml)
#   snakemake -j2 --configfile config/paper.yaml    the paper's parameters (a cluster job)
# See README.md for the DAG and the outputs under results/<study>/.
from importlib.resources import files

from snakemake.utils import min_version, validate

min_version("8.0")

# the hooks that let Snakemake exit as soon as the workflow ends
include: "workflow/rules/hooks.smk"

# the default config only when none is given: `--configfile` must not inherit its keys
if not config:

    configfile: "config/config.yaml"


if "liggghts" in config:
    # cross-code validation: snakemake -j2 crosscheck --configfile config/crosscheck.yaml
    validate(config, "workflow/schemas/crosscheck.schema.yaml")

    include: "workflow/rules/software.smk"
    include: "workflow/rules/crosscheck_common.smk"
    include: "workflow/rules/crosscheck.smk"

    localrules:
        crosscheck,
        cc_config,
        cc_tables,
        cc_html,

elif "levers" in config:
    # the speed-accuracy trade study: snakemake -j2 tradeoff --configfile config/tradeoff.yaml
    validate(config, "workflow/schemas/tradeoff.schema.yaml")

    include: "workflow/rules/software.smk"
    include: "workflow/rules/tradeoff_common.smk"
    include: "workflow/rules/tradeoff.smk"

else:
    # one schema for the workflow and the CLI: the package's own
    validate(config, str(files("silostudy") / "schemas" / "study.schema.yaml"))

    include: "workflow/rules/software.smk"
    include: "workflow/rules/common.smk"
    include: "workflow/rules/simulate.smk"
    include: "workflow/rules/precision.smk"
    include: "workflow/rules/reduce.smk"
    include: "workflow/rules/figures.smk"
    include: "workflow/rules/cg.smk"
    include: "workflow/rules/figures_cg.smk"
    include: "workflow/rules/movie.smk"
    include: "workflow/rules/report.smk"

    # seconds-long steps run on the submitting host, not as cluster jobs
    localrules:
        all,
        fill_config,
        discharge_config,
        plan,
        precision,
        flowrate,
        contrasts,
        fits,
        findings,
        summary,
        findings_html,
        figures,
        kinetic_pressure,
        figures_cg,
        movie,
        table_html,

    rule all:
        input:
            f"{ROOT}/tables/flowrate.nc",
            f"{ROOT}/tables/fits.nc",
            f"{ROOT}/tables/contrasts.nc",
            f"{ROOT}/tables/findings.nc",
            f"{ROOT}/tables/summary.md",
            f"{ROOT}/tables/precision.nc",
            FIGURES,
            [f"{ROOT}/tables/kinetic_pressure.nc"] if HAS_FIELDS else [],
            CG_FIGURES,
            MOVIES,
            TABLE_PAGES,
