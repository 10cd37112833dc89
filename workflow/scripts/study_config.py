"""Rules fill_config and discharge_config: the part of the config a fill / a discharge depends
on (canonical JSON in params.doc), as a YAML file."""
import json

import yaml

with open(snakemake.output[0], "w") as fh:
    yaml.safe_dump(json.loads(snakemake.params.doc), fh, sort_keys=True)
with open(snakemake.log[0], "w") as fh:
    fh.write(snakemake.params.hashes + "\n")
