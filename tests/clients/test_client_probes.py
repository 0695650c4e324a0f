"""The client library exposes probes and consequence links, sync and async, against a real
server, and its prompt composer renders a probe."""

from __future__ import annotations

import asyncio

from physmem_client import AsyncMemoryClient, MemoryClient, RuleDraft, TaskCard, compose
from physmem_client.models import Action, Experience, Outcome

from tests.clients.conftest import FAST
from tests.conftest import ADMIN
from tests.e2e.server import Server

STATE = {"action_type": "insert", "lying": True}
RULE = RuleDraft(
    type="AVOID",
    statement="Do not insert a brick that lies on its side.",
    actions=["insert"],
    when={"key": "lying", "op": "eq", "value": True},
    confidence=0.9,
)


def _step(n: int, success: bool, **extra: object) -> Experience:
    return Experience.model_validate(
        {
            "client_id": f"c-{n}",
            "episode": "9",
            "step": n,
            "action": Action(type="insert"),
            "outcome": Outcome(success=success),
            "symbolic_state": STATE,
            **extra,
        }
    )


def test_probes_and_links_through_the_sync_client(server: Server) -> None:
    with MemoryClient(server.url, ADMIN, "bricks", retry=FAST) as client:
        client.create_space("bricks", TaskCard(name="bricks"), {"probe_after_episodes": 1})
        rule = client.add_rule(RULE)
        client.end_episode("0", True)
        context = client.context("insert", STATE)
        assert [p.rule_id for p in context.probes] == [rule.id]
        prompt = compose(task="t", actions=["insert"], state=STATE, context=context)
        assert "Test once (to check it still holds):" in prompt.text
        assert "Take insert once here" in prompt.text
        client.record_many([_step(0, True, probe_of=rule.id), _step(1, False, caused_by=["c-0"])])
        stored = {e.client_id: e for e in client.experiences(episode="9")}
        assert stored["c-1"].caused_by == [stored["c-0"].id]
        assert stored["c-0"].consequences == [stored["c-1"].id]
        assert stored["c-0"].eventual_success is False
        assert stored["c-0"].probe_of == rule.id


def test_probes_through_the_async_client(server: Server) -> None:
    async def run() -> list[str]:
        async with AsyncMemoryClient(server.url, ADMIN, "bricks", retry=FAST) as client:
            await client.create_space(
                "bricks", TaskCard(name="bricks"), {"probe_after_episodes": 1}
            )
            rule = await client.add_rule(RULE)
            await client.end_episode("0", True)
            context = await client.context("insert", STATE)
            assert context.probes[0].reason == "not tried for 1 episode"
            return [rule.id, context.probes[0].rule_id]

    made, probed = asyncio.run(run())
    assert made == probed
