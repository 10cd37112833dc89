#!/usr/bin/env bash
# Debian packages the system tests need: a real single-node SLURM with accounting (tests/test_slurm.py)
# a headless browser for the report (tests/test_report.py) and LIGGGHTS 3.8 for the cross-check
# (tests/test_crosscheck.py). Installs whatever is missing when it
# can (root + apt-get); otherwise it writes why into the status file, and those tests fail with that
# reason (set SILOSTUDY_SYSTEM_TESTS=skip to skip them on a machine without root).
set -uo pipefail
status=${1:-.venv/system-packages.txt}
mkdir -p "$(dirname "$status")"
packages="slurm-wlm slurmdbd munge mariadb-server chromium fonts-dejavu-core liggghts"
commands="slurmctld slurmd slurmdbd sbatch sacct munged mungekey mariadbd mariadb-install-db chromium liggghts"
missing=""
for c in $commands; do command -v "$c" >/dev/null 2>&1 || missing="$missing $c"; done
if [ -z "$missing" ]; then
    echo "ok: all system packages present ($packages)" > "$status"
    exit 0
fi
if [ "${SILOSTUDY_SYSTEM_TESTS:-}" = "skip" ]; then
    echo "skipped by SILOSTUDY_SYSTEM_TESTS=skip; missing:$missing" > "$status"
    exit 0
fi
if [ "$(id -u)" != 0 ] || ! command -v apt-get >/dev/null 2>&1; then
    echo "cannot install ($packages): needs root and apt-get; missing:$missing" > "$status"
    exit 0
fi
echo "installing Debian packages: $packages (missing:$missing)" >&2
export DEBIAN_FRONTEND=noninteractive
log=$(mktemp)
if ! apt-get install -y --no-install-recommends $packages >"$log" 2>&1; then
    apt-get update >>"$log" 2>&1
    if ! apt-get install -y --no-install-recommends $packages >>"$log" 2>&1; then
        { echo "apt-get install $packages failed:"; tail -n 20 "$log"; } > "$status"
        rm -f "$log"
        exit 0
    fi
fi
rm -f "$log"
echo "ok: installed $packages" > "$status"
