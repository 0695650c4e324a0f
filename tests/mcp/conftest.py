"""A real service on loopback with one seeded space, and how to start `physmem mcp` on it."""

from __future__ import annotations

import os
import sys
import uuid
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path

import pytest
from physmem_client import MemoryClient, RuleDraft, TaskCard

from tests.clients.conftest import FAST
from tests.conftest import ADMIN
from tests.e2e.server import Server

ROOT = Path(__file__).resolve().parents[2]
STATE = {"action_type": "insert", "lying": True}
RULE = RuleDraft(
    type="AVOID",
    statement="Do not insert a brick that lies on its side.",
    actions=["insert"],
    when={"key": "lying", "op": "eq", "value": True},
    confidence=0.9,
)
TASK = TaskCard(
    name="bricks",
    description="insert every brick into its slot",
    actions=["insert", "reorient"],
    key_properties=["lying"],
)


@dataclass(frozen=True)
class Lab:
    """A fresh space (probes after one episode, one principle) and an operator key for it
    alone; space `other` is out of the key's reach."""

    url: str
    space: str
    key: str
    rule_id: str
    workdir: Path
    admin: MemoryClient


@pytest.fixture(scope="package")
def service(tmp_path_factory: pytest.TempPathFactory) -> Iterator[Server]:
    """One service for these tests (it takes seconds to start); each test has its own space."""
    workdir = tmp_path_factory.mktemp("mcp-service")
    # No background cycles: a cycle between two tool calls would judge the rules a scenario
    # reads next (a contradicting probe can demote its principle), at a moment set by the load.
    server = Server(
        f"sqlite:///{workdir / 'mcp.db'}", workdir, ADMIN, {"PHYSMEM_SCHEDULER": "false"}
    ).start()
    try:
        with MemoryClient(server.url, ADMIN, retry=FAST) as admin:
            admin.create_space("other", TaskCard(name="other"))
        yield server
    finally:
        server.stop()


@pytest.fixture
def lab(service: Server, tmp_path: Path) -> Iterator[Lab]:
    space = "lab-" + uuid.uuid4().hex[:8]
    with MemoryClient(service.url, ADMIN, space, retry=FAST) as admin:
        admin.create_space(space, TASK, {"probe_after_episodes": 1})
        rule = admin.add_rule(RULE)
        key = admin.create_key("operator", [space], name="mcp").key
        assert key is not None
        yield Lab(service.url, space, key, rule.id, tmp_path, admin)


def child_env(**extra: str) -> dict[str, str]:
    """What `physmem mcp` needs to import this checkout, and nothing secret unless given."""
    paths = [str(ROOT), str(ROOT / "clients"), os.environ.get("PYTHONPATH", "")]
    return {"PYTHONPATH": os.pathsep.join(p for p in paths if p), **extra}


def physmem_mcp(*args: str) -> list[str]:
    return [sys.executable, "-m", "service", "mcp", *args]
