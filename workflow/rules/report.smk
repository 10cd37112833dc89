# The tables as HTML pages for the report (the netCDF files stay the data of record).

TABLES = ["flowrate", "fits", "contrasts", "precision"] + (["kinetic_pressure"] if HAS_FIELDS
                                                            else [])
TABLE_PAGES = [f"{ROOT}/tables/{t}.html" for t in TABLES] + [f"{ROOT}/tables/findings.html"]


rule table_html:
    input:
        f"{ROOT}/tables/{{table}}.nc",
    output:
        report(f"{ROOT}/tables/{{table}}.html", caption="../report/table.rst",
               category="Tables"),
    wildcard_constraints:
        table="|".join(TABLES),
    log:
        f"{ROOT}/logs/table_html-{{table}}.log",
    conda:
        ENV
    script:
        "../scripts/table_html.py"


rule findings_html:
    input:
        f"{ROOT}/tables/findings.nc",
    output:
        report(f"{ROOT}/tables/findings.html", caption="../report/findings.rst",
               category="Findings"),
    log:
        f"{ROOT}/logs/table_html-findings.log",
    conda:
        ENV
    script:
        "../scripts/table_html.py"
