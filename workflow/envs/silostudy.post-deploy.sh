#!/usr/bin/env bash
# After Snakemake created the conda environment of workflow/envs/silostudy.yaml: install silostudy
# itself from the working copy (the directory Snakemake runs in), without touching the pins.
set -euo pipefail
python -m pip install --no-deps --no-build-isolation --quiet .
