"""`physmem mcp --transport http`: streamable HTTP on loopback, driven by the SDK's client."""

from __future__ import annotations

import json
import socket
import subprocess
import time
from pathlib import Path
from typing import Any

import anyio
import httpx
from mcp import ClientSession
from mcp.client.streamable_http import streamable_http_client
from mcp.types import CallToolResult, TextContent

from tests.e2e.server import free_port
from tests.mcp.conftest import STATE, Lab, child_env, physmem_mcp


def _wait_for(port: int, process: subprocess.Popen[bytes], log: Path) -> None:
    deadline = time.monotonic() + 60
    while time.monotonic() < deadline:
        if process.poll() is not None:
            raise RuntimeError("physmem mcp exited:\n" + log.read_text())
        with socket.socket() as probe:
            if probe.connect_ex(("127.0.0.1", port)) == 0:
                return
        time.sleep(0.1)
    raise RuntimeError("physmem mcp never listened:\n" + log.read_text())


async def _scenario(url: str, lab: Lab) -> list[str]:
    texts: list[str] = []

    async def ok(session: ClientSession, name: str, **arguments: Any) -> dict[str, Any]:
        result = await session.call_tool(name, arguments)
        assert isinstance(result, CallToolResult)
        assert not result.is_error, result.content
        texts.extend(b.text for b in result.content if isinstance(b, TextContent))
        assert result.structured_content is not None
        return result.structured_content

    with anyio.fail_after(60):
        async with (
            streamable_http_client(url) as (read, write),
            ClientSession(read, write) as session,
        ):
            await session.initialize()
            context = await ok(session, "get_context", state=STATE, action_type="insert")
            assert [p["id"] for p in context["principles"]] == [lab.rule_id]
            recorded = await ok(
                session,
                "record_experience",
                episode="7",
                step=0,
                action={"type": "insert"},
                outcome={"success": False},
                symbolic_state=STATE,
            )
            assert recorded["client_id"] == "mcp-7-0"
            assert (await ok(session, "end_episode", episode="7", success=False))[
                "experiences"
            ] == 1
            task = await session.read_resource(f"physmem://spaces/{lab.space}/task")
            card = getattr(task.contents[0], "text", "")
            assert json.loads(card)["name"] == "bricks"
            prompt = await session.get_prompt("planner_prompt", {"state": "the brick lies flat"})
            text = getattr(prompt.messages[0].content, "text", "")
            assert "the brick lies flat" in text
            texts += [card, text]
    return texts


def test_streamable_http_on_loopback(lab: Lab) -> None:
    port = free_port()
    log = lab.workdir / "http.log"
    command = physmem_mcp(
        "--server", lab.url, "--space", lab.space, "--transport", "http", "--port", str(port)
    )
    with log.open("wb") as out:
        process = subprocess.Popen(
            [*command, "--log-level", "INFO"],
            env=child_env(PHYSMEM_KEY=lab.key),
            cwd=lab.workdir,
            stdin=subprocess.DEVNULL,
            stdout=out,
            stderr=subprocess.STDOUT,
        )
    try:
        _wait_for(port, process, log)
        texts = anyio.run(_scenario, f"http://127.0.0.1:{port}/mcp", lab)
        # A page on another origin that resolves its name to 127.0.0.1 is turned away.
        rebound = httpx.post(
            f"http://127.0.0.1:{port}/mcp", headers={"Host": "evil.example"}, json={}, timeout=10
        )
        assert rebound.status_code >= 400
    finally:
        process.terminate()
        try:
            process.wait(10)
        except subprocess.TimeoutExpired:
            process.kill()
            process.wait(10)
    assert lab.key not in log.read_text()
    assert not [text for text in texts if lab.key in text]
