"""Helpers for the tests that run the workflow: a copy of it in a temporary folder, and the
check that a system test's Debian packages are there (installed by tests/system_packages.sh)."""
import os
import shutil
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
SNAKEMAKE = [sys.executable, "-m", "snakemake"]


def workdir(tmp_path: Path) -> Path:
    """A copy of the workflow (Snakefile, rules, config, profiles) in a temporary folder."""
    tmp_path.mkdir(parents=True, exist_ok=True)
    for name in ("Snakefile", "workflow", "config", "profiles"):
        src = ROOT / name
        if src.is_dir():
            shutil.copytree(src, tmp_path / name, symlinks=False)
        else:
            shutil.copy(src, tmp_path / name)
    return tmp_path


def require_system(commands) -> None:
    """Fail (not skip) when a system test's commands are missing, with the installer's reason.

    Skips only when the user asked for it with SILOSTUDY_SYSTEM_TESTS=skip."""
    missing = [c for c in commands if shutil.which(c) is None]
    if not missing:
        return
    if os.environ.get("SILOSTUDY_SYSTEM_TESTS") == "skip":
        pytest.skip(f"SILOSTUDY_SYSTEM_TESTS=skip and missing: {', '.join(missing)}")
    status = ROOT / ".venv" / "system-packages.txt"
    reason = status.read_text().strip() if status.exists() else (
        "tests/system_packages.sh has not run (make test runs it)")
    pytest.fail(f"missing system commands {', '.join(missing)}: {reason}", pytrace=False)
