"""How refusals read, and that the key is blanked in error text and log lines alike."""

from __future__ import annotations

import asyncio
import logging
import sys

import pytest
from physmem_client.errors import Invalid, NotFound, Unauthorized, Unavailable
from physmem_client.mcp.cli import ScrubbingFormatter
from physmem_client.mcp.spaces import NoSpace, SpaceClients

KEY = "pm_secret_" + "k" * 24


def test_refusals_read_as_status_meaning_and_detail() -> None:
    spaces = SpaceClients("http://127.0.0.1:9", KEY)
    assert spaces.explain(NotFound(404, "no space 'x'")) == "404 (not found): no space 'x'"
    invalid = Invalid(
        422,
        [
            {"loc": ["body", "when"], "msg": "Value error, when.op: unknown operator 'x'"},
            {"loc": ["body"], "msg": "Field required"},
        ],
    )
    assert spaces.explain(invalid) == (
        "422 (invalid): when: when.op: unknown operator 'x'; Field required"
    )
    down = spaces.explain(Unavailable(0, "GET /v1/spaces: connection refused"))
    assert down.startswith("no answer (the memory service is unreachable)")
    echoed = spaces.explain(Unauthorized(401, f"bad key {KEY}"))
    assert KEY not in echoed
    assert "[key]" in echoed


def test_a_call_without_a_space_needs_a_default() -> None:
    with pytest.raises(NoSpace):
        SpaceClients("http://127.0.0.1:9", KEY)()

    async def made() -> str:
        async with SpaceClients("http://127.0.0.1:9", KEY, "lab") as spaces:
            return spaces(None).space

    assert asyncio.run(made()) == "lab"


def test_log_lines_never_carry_the_key() -> None:
    formatter = ScrubbingFormatter(KEY)
    try:
        raise RuntimeError(f"sent {KEY}")
    except RuntimeError:
        record = logging.LogRecord(
            "t", logging.ERROR, __file__, 1, "with %s", (KEY,), sys.exc_info()
        )
    line = formatter.format(record)
    assert KEY not in line
    assert line.count("[key]") == 2
