# Local runs (picked up automatically by `snakemake` in this folder).
cores: 2
printshellcmds: false
rerun-incomplete: true
keep-going: true          # a failed run marks only its own job failed
latency-wait: 5
