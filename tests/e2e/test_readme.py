"""The README's curl walk-through, run exactly as written against a real server."""

from __future__ import annotations

import os
import re
import shutil
import subprocess
from pathlib import Path

import pytest

from tests.conftest import ADMIN
from tests.e2e.server import Server

README = Path(__file__).resolve().parents[2] / "README.md"


def walkthrough() -> str:
    text = README.read_text()
    block = re.search(
        r"<!-- walkthrough:start -->\n```bash\n(.*?)```\n<!-- walkthrough:end -->", text, re.S
    )
    assert block, "README.md lost its walk-through markers"
    return block.group(1)


@pytest.mark.skipif(shutil.which("curl") is None, reason="curl is not installed")
def test_readme_walkthrough_runs_as_written(tmp_path: Path) -> None:
    server = Server(f"sqlite:///{tmp_path / 'readme.db'}", tmp_path, ADMIN).start()
    try:
        script = tmp_path / "walkthrough.sh"
        script.write_text(walkthrough())
        done = subprocess.run(
            ["bash", "-euo", "pipefail", str(script)],
            cwd=tmp_path,
            capture_output=True,
            text=True,
            timeout=120,
            env={**os.environ, "PM": server.url, "KEY": ADMIN},
        )
    finally:
        server.stop()
    assert done.returncode == 0, done.stdout + done.stderr
    out = done.stdout
    assert '"surprise":true' in out
    assert "## Learned Principles (Apply these!)" in out
    assert "[90%] [AVOID] Do not place heavy boxes on layer 3 or higher." in out
    lines = out.splitlines()
    assert "1.0" in lines
    assert "412" in lines
    assert "update" in lines
    assert '"principles":1' in out.replace(" ", "")
    assert (tmp_path / "prior.json").exists()
