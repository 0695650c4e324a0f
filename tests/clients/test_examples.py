"""The examples in clients/examples run as written against a real server."""

from __future__ import annotations

import json
import os
import re
import subprocess
import sys
from pathlib import Path

from tests.conftest import ADMIN
from tests.e2e.server import Server

EXAMPLES = Path(__file__).resolve().parents[2] / "clients" / "examples"


def _run(script: str, url: str, key: str, tmp: Path) -> str:
    done = subprocess.run(
        [sys.executable, str(EXAMPLES / script)],
        capture_output=True,
        text=True,
        timeout=120,
        check=False,
        env={
            **os.environ,
            "PHYSMEM_URL": url,
            "PHYSMEM_KEY": key,
            "PHYSMEM_OUTBOX": str(tmp / "outbox.db"),
        },
    )
    assert done.returncode == 0, done.stdout + done.stderr
    return done.stdout


def test_operator_robot_and_planner_examples(tmp_path: Path) -> None:
    server = Server(f"sqlite:///{tmp_path / 'x.db'}", tmp_path, ADMIN).start()
    try:
        keys = json.loads(_run("operator_setup.py", server.url, ADMIN, tmp_path))
        assert keys["pinned"] is True
        robot = _run("robot_loop.py", server.url, keys["robot_key"], tmp_path)
        assert "0 pending, 0 refused" in robot
        planner = _run("planner_loop.py", server.url, keys["planner_key"], tmp_path)
        assert "## Long-term memory" in planner
        # 90% as seeded, or what a background cycle made of the robot's consistent inserts.
        served = r"\[\d+%\] \[AVOID\] Do not insert a brick while another brick blocks its slot\."
        assert re.search(served, planner), planner
        assert "3 times in a row" in planner
        assert f"{keys['principle']}: predicts failure for insert here" in planner
    finally:
        server.stop()
