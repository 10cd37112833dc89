"""A rule's `params.doc` as a YAML file (its output), with an empty log."""
import yaml

from silostudy.io import write_text

write_text(yaml.safe_dump(snakemake.params.doc, sort_keys=True), snakemake.output[0])
open(snakemake.log[0], "w").close()
