# Local runs (picked up automatically by `snakemake` in this folder).
cores: 2
printshellcmds: false
rerun-incomplete: true
keep-going: true          # a failed run marks only its own job failed
latency-wait: 5
# The greedy job selector, not the default ILP one: each ILP selection starts a CBC solver with
# two threads beside the two simulations, and on the trade study's 442-job DAG one selection ran
# for 10.5 min (snakemake holds its scheduler lock meanwhile, so finished jobs are not reaped and
# no job starts: a fill and a discharge sat finished for 9 and 4 min; 2026-12-18, this machine).
# Every job here asks for `threads` <= cores, which the greedy selector packs as well.
scheduler: greedy
