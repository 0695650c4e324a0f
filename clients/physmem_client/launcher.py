"""A `physmem serve` of one's own, for the benchmark harness and `physmem demo`: loopback, a
temporary SQLite database unless another is named, no background scheduler (the caller runs a
cycle after each episode), no rate limit. It stops when the caller is done."""

from __future__ import annotations

import os
import secrets
import socket
import subprocess
import sys
import tempfile
import time
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

import httpx


def free_port() -> int:
    """A loopback port nothing listens on now."""
    with socket.socket() as probe:
        probe.bind(("127.0.0.1", 0))
        return int(probe.getsockname()[1])


@contextmanager
def local_service(
    timeout: float = 90.0, database_url: str | None = None
) -> Iterator[tuple[str, str]]:
    """Yields (url, admin key) of a fresh service; its folder is removed afterwards."""
    key = "sim-" + secrets.token_urlsafe(24)
    port = free_port()
    with tempfile.TemporaryDirectory(prefix="physmem-sim-") as folder:
        env = {
            **os.environ,
            "PHYSMEM_DATA_DIR": folder,
            "PHYSMEM_ADMIN_KEY": key,
            "PHYSMEM_SCHEDULER": "false",
            "PHYSMEM_RATE_LIMIT_PER_SECOND": "0",
            "PHYSMEM_LOG_LEVEL": "WARNING",
            "PHYSMEM_MAX_BATCH": "5000",
        }
        # Never a database the environment names by chance: the temporary one, or the one asked for.
        env.pop("PHYSMEM_DATABASE_URL", None)
        if database_url is not None:
            env["PHYSMEM_DATABASE_URL"] = database_url
        log = (Path(folder) / "service.log").open("ab")
        process = subprocess.Popen(
            [sys.executable, "-m", "service", "serve", "--host", "127.0.0.1", "--port", str(port)],
            cwd=folder,
            env=env,
            stdout=log,
            stderr=subprocess.STDOUT,
        )
        url = f"http://127.0.0.1:{port}"
        try:
            deadline = time.monotonic() + timeout
            while True:
                if process.poll() is not None:
                    raise RuntimeError(f"the service exited with {process.returncode}")
                try:
                    if httpx.get(f"{url}/readyz", timeout=2).status_code == 200:
                        break
                except httpx.TransportError:
                    pass
                if time.monotonic() > deadline:
                    raise RuntimeError("the service did not become ready")
                time.sleep(0.2)
            yield url, key
        finally:
            process.terminate()
            try:
                process.wait(timeout=20)
            except subprocess.TimeoutExpired:
                process.kill()
                process.wait()
            log.close()
