"""Schemathesis against openapi.yaml over every operation: no 5xx, no answer that breaks the
documented schema, status codes or content types. Time-bounded by PHYSMEM_FUZZ_SECONDS."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import httpx
import pytest

from tests.conftest import ADMIN
from tests.e2e.server import Server

ROOT = Path(__file__).resolve().parents[2]
CHECKS = (
    "not_a_server_error,response_schema_conformance,status_code_conformance,"
    "content_type_conformance"
)


@pytest.mark.skipif(
    not (Path(sys.executable).parent / "schemathesis").exists(),
    reason="schemathesis is not installed in this environment",
)
@pytest.mark.parametrize("database_url", ["sqlite"], indirect=True)
def test_fuzzing_finds_no_server_error_and_no_schema_break(
    database_url: str, tmp_path: Path
) -> None:
    server = Server(
        database_url,
        tmp_path,
        ADMIN,
        {"PHYSMEM_RATE_LIMIT_PER_SECOND": "0", "PHYSMEM_SCHEDULER": "false"},
    ).start()
    try:
        headers = {"Authorization": f"Bearer {ADMIN}"}
        httpx.post(
            server.url + "/v1/spaces",
            headers=headers,
            json={"name": "lab", "task": {"name": "lab"}},
        ).raise_for_status()
        executable = Path(sys.executable).parent / "schemathesis"
        done = subprocess.run(
            [
                str(executable),
                "--config-file",
                str(ROOT / "schemathesis.toml"),
                "run",
                str(ROOT / "openapi.yaml"),
                "--url",
                server.url,
                "--checks",
                CHECKS,
                "--max-time",
                os.environ.get("PHYSMEM_FUZZ_SECONDS", "60"),
                # One worker: with two, the tool trips over a race in its own code.
                "--workers",
                "1",
                "--suppress-health-check",
                "all",
                "--seed",
                "1",
                "--no-color",
            ],
            capture_output=True,
            text=True,
            timeout=600,
            check=False,
            cwd=tmp_path,
            env={**os.environ, "PHYSMEM_KEY": ADMIN},
        )
    finally:
        server.stop()
    lines = done.stdout.splitlines()
    start = next(
        (n for n, line in enumerate(lines) if "ERRORS" in line or "FAILURES" in line),
        max(0, len(lines) - 60),
    )
    summary = "\n".join(line[:300] for line in lines[start : start + 80])
    assert done.returncode == 0, summary
