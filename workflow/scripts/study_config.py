"""Rule study_config: the parts of the config a fill / a discharge depends on, as YAML files."""
import yaml

for path, doc in ((snakemake.output.fill, snakemake.params.fill),
                  (snakemake.output.discharge, snakemake.params.discharge)):
    with open(path, "w") as fh:
        yaml.safe_dump(doc, fh, sort_keys=True)
with open(snakemake.log[0], "w") as fh:
    fh.write(snakemake.params.hashes + "\n")
