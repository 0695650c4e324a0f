"""A real server on loopback for the client tests, and a quick retry policy."""

from __future__ import annotations

from collections.abc import Iterator
from pathlib import Path

import pytest
from physmem_client import RetryPolicy

from tests.conftest import ADMIN
from tests.e2e.server import Server

FAST = RetryPolicy(attempts=4, backoff=0.01, max_backoff=0.05)


@pytest.fixture
def server(tmp_path: Path) -> Iterator[Server]:
    running = Server(f"sqlite:///{tmp_path / 'c.db'}", tmp_path, ADMIN).start()
    yield running
    running.stop()
