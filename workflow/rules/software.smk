# The software every rule runs: the silostudy CLI and the rules' conda environment.
import sys

from snakemake.settings.types import DeploymentMethod

# under --software-deployment-method conda the rules' environment (workflow/envs/silostudy.yaml,
# the pins of environment.lock) provides `python`; else the interpreter that runs Snakemake (no
# reliance on PATH)
SILOSTUDY = ("python -m silostudy.cli"
             if DeploymentMethod.CONDA in workflow.deployment_settings.deployment_method
             else f"{sys.executable} -m silostudy.cli")
ENV = "../envs/silostudy.yaml"
