"""Rule table_html: tables/NAME.nc -> tables/NAME.html (for the report)."""
import sys

from silostudy.reduce.html import write_table_html

sys.stderr = open(snakemake.log[0], "w")
print(f"wrote {write_table_html(snakemake.input[0], snakemake.output[0])}", file=sys.stderr)
