"""A rule's `params.doc` as a YAML file (its output), with an empty log."""
import yaml

with open(snakemake.output[0], "w") as fh:
    yaml.safe_dump(snakemake.params.doc, fh, sort_keys=True)
open(snakemake.log[0], "w").close()
