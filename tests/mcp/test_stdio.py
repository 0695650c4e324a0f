"""`physmem mcp` over stdio, driven by the SDK's own client against a real service: every tool,
the resources and the prompt; the service's refusals as tool errors; the key nowhere."""

from __future__ import annotations

import json
from collections.abc import Awaitable, Callable
from pathlib import Path
from typing import Any

import anyio
import pytest
from mcp import ClientSession, StdioServerParameters, stdio_client
from mcp.shared.exceptions import MCPError
from mcp.types import CallToolResult, TextContent

from tests.mcp.conftest import STATE, Lab, child_env, physmem_mcp

TOOLS = {
    "record_experience",
    "end_episode",
    "get_context",
    "list_principles",
    "propose_principle",
    "explain_rule",
}


class Transcript:
    """Every tool call through one session, with all the text that came back."""

    def __init__(self, session: ClientSession) -> None:
        self.session = session
        self.texts: list[str] = []

    async def call(self, name: str, **arguments: Any) -> CallToolResult:
        result = await self.session.call_tool(name, arguments)
        assert isinstance(result, CallToolResult)
        self.texts += [block.text for block in result.content if isinstance(block, TextContent)]
        self.texts.append(json.dumps(result.structured_content))
        return result

    async def ok(self, name: str, **arguments: Any) -> dict[str, Any]:
        result = await self.call(name, **arguments)
        assert not result.is_error, result.content
        assert result.structured_content is not None
        return result.structured_content

    async def refused(self, name: str, **arguments: Any) -> str:
        result = await self.call(name, **arguments)
        assert result.is_error
        block = result.content[0]
        assert isinstance(block, TextContent)
        return block.text


def over_stdio(
    lab: Lab, args: list[str], env: dict[str, str], stderr: Path
) -> Callable[[Callable[[Transcript], Awaitable[None]]], list[str]]:
    """Runs a scenario against a fresh `physmem mcp` process; answers the texts it saw."""
    command = physmem_mcp("--server", lab.url, "--log-level", "INFO", *args)
    params = StdioServerParameters(
        command=command[0], args=command[1:], env=env, cwd=str(lab.workdir)
    )

    def run(scenario: Callable[[Transcript], Awaitable[None]]) -> list[str]:
        transcript: list[Transcript] = []

        async def main() -> None:
            with stderr.open("w") as errlog, anyio.fail_after(120):
                async with (
                    stdio_client(params, errlog=errlog) as (read, write),
                    ClientSession(read, write) as session,
                ):
                    await session.initialize()
                    transcript.append(Transcript(session))
                    await scenario(transcript[0])

        anyio.run(main)
        return transcript[0].texts

    return run


def test_every_tool_resource_and_the_prompt(lab: Lab) -> None:
    stderr = lab.workdir / "stdio.err"
    run = over_stdio(lab, ["--space", lab.space], child_env(PHYSMEM_KEY=lab.key), stderr)
    proposed: list[str] = []

    async def scenario(t: Transcript) -> None:
        tools = {tool.name: tool for tool in (await t.session.list_tools()).tools}
        assert set(tools) == TOOLS
        assert all(tool.description for tool in tools.values())
        recorded = tools["record_experience"].input_schema["properties"]
        assert {"caused_by", "probe_of", "symbolic_state", "client_id"} <= set(recorded)

        ended = await t.ok("end_episode", episode="0", success=True)
        assert ended["number"] == 1
        context = await t.ok("get_context", state=STATE, action_type="insert")
        assert [p["id"] for p in context["principles"]] == [lab.rule_id]
        assert [p["rule_id"] for p in context["probes"]] == [lab.rule_id]
        assert "## Learned Principles (Apply these!)" in context["prompt_block"]

        probe = {"type": "insert", "text": "insert the lying brick"}
        first = await t.ok(
            "record_experience",
            episode="1",
            step=0,
            action=probe,
            outcome={"success": True},
            symbolic_state=STATE,
            probe_of=lab.rule_id,
        )
        assert first["client_id"] == "mcp-1-0"
        await t.ok(
            "record_experience",
            episode="1",
            step=1,
            action={"type": "reorient"},
            outcome={"success": False, "fail_tag": "jammed"},
            symbolic_state={"action_type": "reorient", "lying": False},
            caused_by=["mcp-1-0"],
        )

        listed = await t.ok("list_principles")
        assert [r["id"] for r in listed["rules"]] == [lab.rule_id]
        hypothesis = await t.ok(
            "propose_principle",
            type="PREFER",
            statement="Reorient a lying brick before inserting it.",
            actions=["reorient"],
            when={"key": "lying", "op": "eq", "value": True},
            evidence="inserting it lying jammed the slot later",
        )
        assert (hypothesis["tier"], hypothesis["status"]) == ("hypothesis", "testing")
        proposed.append(hypothesis["id"])
        testing = await t.ok("list_principles", tier="hypothesis", status="testing")
        assert hypothesis["id"] in [r["id"] for r in testing["rules"]]
        assert hypothesis["id"] not in [r["id"] for r in (await t.ok("list_principles"))["rules"]]
        explained = await t.ok("explain_rule", rule_id=lab.rule_id)
        assert explained["rule"]["statement"] == "Do not insert a brick that lies on its side."
        assert explained["history"][0]["change"] == "create"
        assert (await t.ok("explain_rule", rule_id=hypothesis["id"]))["rule"]["tier"] == (
            "hypothesis"
        )

        uris = {str(r.uri) for r in (await t.session.list_resources()).resources}
        home = f"physmem://spaces/{lab.space}"
        assert uris == {f"{home}/principles", f"{home}/task"}
        principles = await t.session.read_resource(f"{home}/principles")
        task = await t.session.read_resource(f"{home}/task")
        for read in (principles, task):
            t.texts += [getattr(c, "text", "") for c in read.contents]
        rules = json.loads(getattr(principles.contents[0], "text", ""))["rules"]
        assert [r["id"] for r in rules] == [lab.rule_id]
        assert json.loads(getattr(task.contents[0], "text", ""))["actions"] == [
            "insert",
            "reorient",
        ]

        prompts = (await t.session.list_prompts()).prompts
        assert [p.name for p in prompts] == ["planner_prompt"]
        prompt = await t.session.get_prompt(
            "planner_prompt",
            {
                "state": json.dumps(STATE),
                "action_type": "insert",
                "last_actions": "insert, insert, insert",
            },
        )
        text = getattr(prompt.messages[0].content, "text", "")
        t.texts.append(text)
        for section in ("## Task", "## Long-term memory", "## Working memory", "## Action request"):
            assert section in text
        assert "bricks: insert every brick into its slot" in text
        assert "[90%] [AVOID] Do not insert a brick that lies on its side." in text
        assert "You chose 'insert' 3 times in a row" in text

        # The service's refusals, in its own words.
        assert "403" in await t.refused("get_context", space="other")
        missing = await t.refused("explain_rule", rule_id="nope")
        assert "404" in missing
        assert "'nope'" in missing
        invalid = await t.refused(
            "propose_principle", type="AVOID", statement="x", when={"key": "k", "op": "bogus"}
        )
        assert "422 (invalid): when: when.op: unknown operator 'bogus'" in invalid
        conflict = await t.refused(
            "record_experience",
            episode="1",
            step=0,
            action={"type": "reorient"},
            outcome={"success": True},
        )
        assert "409 (conflict)" in conflict
        assert (await t.ok("get_context"))["prompt_block"] is not None

    texts = run(scenario)
    stored = {e.client_id: e for e in lab.admin.experiences(episode="1")}
    assert stored["mcp-1-0"].probe_of == lab.rule_id
    assert stored["mcp-1-1"].caused_by == [stored["mcp-1-0"].id]
    assert lab.admin.rule(proposed[0], "hypothesis").status == "testing"
    log = stderr.read_text()
    assert "failed" in log  # INFO shows the refused calls
    assert lab.key not in log
    assert not [text for text in texts if lab.key in text]


def test_a_bad_key_and_no_space_come_back_as_errors(lab: Lab) -> None:
    stderr = lab.workdir / "bad.err"
    bad = "pm_not_a_key_" + "z" * 24
    run = over_stdio(lab, ["--key", bad], child_env(), stderr)

    async def scenario(t: Transcript) -> None:
        unauthorized = await t.refused("get_context", space=lab.space)
        assert "401 (the key is missing, unknown or revoked)" in unauthorized
        assert "space" in await t.refused("list_principles")
        assert (await t.session.list_resources()).resources == []
        with pytest.raises(MCPError, match="401"):
            await t.session.read_resource(f"physmem://spaces/{lab.space}/task")
        with pytest.raises(MCPError, match="401"):
            await t.session.get_prompt("planner_prompt", {"state": "{}", "space": lab.space})
        # Still serving after all that.
        ended = await t.refused("end_episode", episode="1", success=True, space=lab.space)
        assert "401" in ended

    texts = run(scenario)
    assert bad not in stderr.read_text()
    assert not [text for text in texts if bad in text]
