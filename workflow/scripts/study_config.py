"""Rules fill_config and discharge_config: the part of the config a fill / a discharge depends
on (canonical JSON in params.doc), as a YAML file."""
import json

import yaml

from silostudy.io import write_text

write_text(yaml.safe_dump(json.loads(snakemake.params.doc), sort_keys=True), snakemake.output[0])
with open(snakemake.log[0], "w") as fh:
    fh.write(snakemake.params.hashes + "\n")
