# The tables as HTML pages for the report (the netCDF files stay the data of record).

TABLES = ["flowrate", "fits"] + (["kinetic_pressure"] if CG_RUNS else [])
TABLE_PAGES = [f"{ROOT}/tables/{t}.html" for t in TABLES]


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
    script:
        "../scripts/table_html.py"
