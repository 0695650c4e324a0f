"""scripts/: serve.sh installs only when what decides the install changed; test.sh always."""

from __future__ import annotations

import shutil
import subprocess
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]

# Stands in for .venv/bin/python: notes each pip call; the project's install fails while
# FAIL_INSTALL is there.
_FAKE_PYTHON = """#!/usr/bin/env bash
echo "$*" >> "$(dirname "$0")/../calls"
case "$*" in *" -e "*) [ ! -e "$(dirname "$0")/../FAIL_INSTALL" ] ;; esac
"""


def _checkout(tmp_path: Path) -> Path:
    repo = tmp_path / "repo"
    (repo / "scripts").mkdir(parents=True)
    (repo / "clients").mkdir()
    shutil.copy(ROOT / "scripts" / "venv.sh", repo / "scripts" / "venv.sh")
    shutil.copy(ROOT / "pyproject.toml", repo / "pyproject.toml")
    shutil.copy(ROOT / "clients" / "pyproject.toml", repo / "clients" / "pyproject.toml")
    python = repo / ".venv" / "bin" / "python"
    python.parent.mkdir(parents=True)
    python.write_text(_FAKE_PYTHON)
    python.chmod(0o755)
    return repo


def _installs(repo: Path, extras: str = "postgres") -> int:
    """How many times pip installed the project in this run of the serve.sh setup."""
    calls = repo / ".venv" / "calls"
    before = calls.read_text().count("install --quiet -e") if calls.exists() else 0
    subprocess.run(
        [
            "bash",
            "-c",
            f'set -euo pipefail; source scripts/venv.sh; physmem_venv_if_changed "{extras}"',
        ],
        cwd=repo,
        env={"PATH": "/usr/bin:/bin", "PYTHON": str(repo / ".venv" / "bin" / "python")},
        capture_output=True,
        timeout=60,
        check=False,
    )
    return calls.read_text().count("install --quiet -e") - before


def test_serve_setup_installs_only_when_packaging_changed(tmp_path: Path) -> None:
    repo = _checkout(tmp_path)
    assert _installs(repo) == 1
    assert _installs(repo) == 0
    with (repo / "pyproject.toml").open("a") as pyproject:
        pyproject.write("\n# a new dependency, say\n")
    assert _installs(repo) == 1
    assert _installs(repo) == 0
    assert _installs(repo, "postgres,semantic") == 1
    (repo / "clients" / "pyproject.toml").write_text("changed")
    assert _installs(repo, "postgres,semantic") == 1


def test_a_failed_install_is_tried_again(tmp_path: Path) -> None:
    repo = _checkout(tmp_path)
    (repo / ".venv" / "FAIL_INSTALL").touch()
    assert _installs(repo) == 1
    (repo / ".venv" / "FAIL_INSTALL").unlink()
    assert _installs(repo) == 1
    assert _installs(repo) == 0


def test_serve_uses_the_stamp_and_test_installs_every_time() -> None:
    assert 'physmem_venv_if_changed "postgres,demo"' in (ROOT / "scripts" / "serve.sh").read_text()
    assert '\nphysmem_venv "all"\n' in (ROOT / "scripts" / "test.sh").read_text()
