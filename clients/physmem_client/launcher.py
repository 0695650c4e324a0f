"""A `physmem serve` of one's own on loopback: the one launcher of the harness, `physmem demo`,
the benchmarks (bench/_server.py) and the end-to-end tests (tests/e2e/server.py).

It lives in the client library because that is the one package all of its users already
depend on: the service depends on physmem-client, the harness reaches the service only through
physmem-client (it imports no `service` module), and bench/ and tests/ sit above both. In
`service/` it would make the harness import the server, and in tests/ or bench/ it would make the
shipped harness and demo import code that is not shipped. It imports nothing of the service:
it runs `python -m service serve` as a child process, so it works wherever the service is
installed beside the client and `import physmem_client` stays free of server code.
"""

from __future__ import annotations

import os
import secrets
import signal
import socket
import subprocess
import sys
import tempfile
import time
from collections.abc import Iterator, Mapping
from contextlib import contextmanager
from pathlib import Path

import httpx


def free_port() -> int:
    """A loopback port nothing listens on now."""
    with socket.socket() as probe:
        probe.bind(("127.0.0.1", 0))
        return int(probe.getsockname()[1])


class LocalService:
    """One `physmem serve` child on a free loopback port, with its log in ``workdir``.

    The database is ``database_url``, or else a SQLite file in ``workdir``; a
    PHYSMEM_DATABASE_URL that the environment names by chance is never used. The admin key is
    ``admin_key``, or a fresh random one. ``start`` waits for /readyz; ``stop`` terminates and
    kills after ``stop_timeout``; ``kill`` is a crash. It may be started again after either, on
    the same port and database.
    """

    def __init__(
        self,
        workdir: Path,
        database_url: str | None = None,
        admin_key: str | None = None,
        env: Mapping[str, str] | None = None,
        workers: int = 1,
        stop_timeout: float = 10.0,
    ) -> None:
        self.workdir = workdir
        self.admin_key = admin_key or "pm-local-" + secrets.token_urlsafe(24)
        self.port = free_port()
        self.url = f"http://127.0.0.1:{self.port}"
        self.log_path = workdir / f"server-{self.port}.log"
        self.stop_timeout = stop_timeout
        self.env = {
            **os.environ,
            "PHYSMEM_DATABASE_URL": database_url
            or f"sqlite:///{(workdir / 'physmem.db').as_posix()}",
            "PHYSMEM_ADMIN_KEY": self.admin_key,
            "PHYSMEM_LOG_LEVEL": "WARNING",
            **(env or {}),
        }
        self.command = [sys.executable, "-m", "service", "serve", "--host", "127.0.0.1"]
        self.command += ["--port", str(self.port), "--workers", str(workers)]
        self.process: subprocess.Popen[bytes] | None = None

    def start(self, timeout: float = 60.0) -> LocalService:
        with self.log_path.open("ab") as log:
            self.process = subprocess.Popen(
                self.command, cwd=self.workdir, env=self.env, stdout=log, stderr=subprocess.STDOUT
            )
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            if self.process.poll() is not None:
                raise RuntimeError(
                    f"the service exited with {self.process.returncode}:\n" + self.log()
                )
            try:
                if httpx.get(self.url + "/readyz", timeout=1).status_code == 200:
                    return self
            except httpx.HTTPError:
                pass
            time.sleep(0.1)
        self.stop()
        raise RuntimeError("the service never became ready:\n" + self.log())

    def kill(self) -> None:
        """SIGKILL: no shutdown hooks, no flushing, as in a crash."""
        assert self.process is not None
        self.process.send_signal(signal.SIGKILL)
        self.process.wait(self.stop_timeout)

    def stop(self) -> None:
        if self.process is not None and self.process.poll() is None:
            self.process.terminate()
            try:
                self.process.wait(self.stop_timeout)
            except subprocess.TimeoutExpired:
                self.process.kill()
                self.process.wait(self.stop_timeout)

    def log(self) -> str:
        """The end of the service's log, for an error message."""
        return self.log_path.read_text(errors="replace")[-4000:] if self.log_path.exists() else ""


@contextmanager
def local_service(
    timeout: float = 90.0, database_url: str | None = None
) -> Iterator[tuple[str, str]]:
    """Yields (url, admin key) of a fresh service for the harness and `physmem demo`: no
    background scheduler (the caller runs a cycle after each episode), no rate limit, large
    batches. Its folder, with the temporary database, is removed afterwards."""
    with tempfile.TemporaryDirectory(prefix="physmem-sim-") as folder:
        env = {
            "PHYSMEM_DATA_DIR": folder,
            "PHYSMEM_SCHEDULER": "false",
            "PHYSMEM_RATE_LIMIT_PER_SECOND": "0",
            "PHYSMEM_MAX_BATCH": "5000",
        }
        running = LocalService(
            Path(folder), database_url, "sim-" + secrets.token_urlsafe(24), env, stop_timeout=20.0
        )
        try:
            yield running.start(timeout).url, running.admin_key
        finally:
            running.stop()
