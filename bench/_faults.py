"""Helpers of the reliability runs: throwaway PostgreSQL databases and raw server processes."""

from __future__ import annotations

import os
import socket
import subprocess
import sys
import time
import uuid
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

import httpx
from sqlalchemy import create_engine, text
from sqlalchemy.engine import make_url

POSTGRES = os.environ.get(
    "PHYSMEM_TEST_POSTGRES_URL", "postgresql+psycopg://postgres@127.0.0.1:5432/test"
)


@contextmanager
def fresh_postgres(admin_url: str = POSTGRES) -> Iterator[str]:
    """A brand-new, empty database on the server of ``admin_url``, dropped afterwards."""
    name = f"physmem_rel_{uuid.uuid4().hex[:10]}"
    admin = create_engine(admin_url, isolation_level="AUTOCOMMIT")
    with admin.connect() as connection:
        connection.execute(text(f'CREATE DATABASE "{name}"'))
    try:
        yield make_url(admin_url).set(database=name).render_as_string(hide_password=False)
    finally:
        with admin.connect() as connection:
            connection.execute(text(f'DROP DATABASE IF EXISTS "{name}" WITH (FORCE)'))
        admin.dispose()


def free_port() -> int:
    with socket.socket() as probe:
        probe.bind(("127.0.0.1", 0))
        return int(probe.getsockname()[1])


class Process:
    """One `physmem serve`, started without waiting for it."""

    def __init__(self, database_url: str, workdir: Path, admin: str, env: dict[str, str]) -> None:
        self.port = free_port()
        self.url = f"http://127.0.0.1:{self.port}"
        self.log = workdir / f"server-{self.port}.log"
        with self.log.open("wb") as out:
            self.process = subprocess.Popen(
                [sys.executable, "-m", "service", "serve", "--port", str(self.port)],
                cwd=workdir,
                stdout=out,
                stderr=subprocess.STDOUT,
                env={
                    **os.environ,
                    "PHYSMEM_DATABASE_URL": database_url,
                    "PHYSMEM_ADMIN_KEY": admin,
                    "PHYSMEM_LOG_LEVEL": "WARNING",
                    **env,
                },
            )

    def wait_ready(self, timeout: float) -> str | None:
        """None once /readyz answers 200; otherwise why not (it exited, or time ran out)."""
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            if self.process.poll() is not None:
                lines = self.log.read_text(errors="replace").strip().splitlines()
                said = next(
                    (x for x in reversed(lines) if "Error" in x), lines[-1] if lines else ""
                )
                return f"exited {self.process.returncode}: {said.strip()[:300]}"
            try:
                if httpx.get(self.url + "/readyz", timeout=1).status_code == 200:
                    return None
            except httpx.HTTPError:
                pass
            time.sleep(0.05)
        return "not ready in time"

    def kill(self) -> None:
        self.process.kill()
        self.process.wait(10)

    def stop(self) -> None:
        if self.process.poll() is None:
            self.process.terminate()
            try:
                self.process.wait(10)
            except subprocess.TimeoutExpired:
                self.kill()
