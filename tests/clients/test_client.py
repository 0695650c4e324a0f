"""MemoryClient and AsyncMemoryClient against a real server, and retries against a flaky one."""

from __future__ import annotations

import asyncio

import pytest
from physmem_client import (
    Action,
    AsyncMemoryClient,
    Conflict,
    Experience,
    Invalid,
    MemoryClient,
    NotFound,
    Outcome,
    PreconditionFailed,
    RuleChanges,
    RuleDraft,
    TaskCard,
    Unavailable,
    evaluate,
)

from tests.clients.conftest import FAST
from tests.clients.flaky import flaky_server, lossy_proxy
from tests.conftest import ADMIN
from tests.e2e.server import Server
from tests.synthetic import World

AVOID = RuleDraft(
    type="AVOID",
    statement="Do not insert into a blocked slot.",
    actions=["insert"],
    when={"key": "target_blocked_by_colors", "op": "nonempty"},
    confidence=0.9,
)


def test_operator_and_robot_flow(server: Server) -> None:
    with MemoryClient(server.url, ADMIN, "lab", retry=FAST) as admin:
        admin.create_space("lab", TaskCard(name="lab", actions=["pick", "insert"]))
        robot_key = admin.create_key("robot", ["lab"]).key
        assert robot_key
        rule = admin.add_rule(AVOID)
        assert rule.etag
        assert rule.tier == "principle"
        with pytest.raises(Conflict):
            admin.add_rule(AVOID)
        changed = admin.update_rule(rule, RuleChanges(confidence=0.95))
        with pytest.raises(PreconditionFailed):
            admin.update_rule(rule, RuleChanges(confidence=0.5))
        assert changed.confidence == 0.95
        assert [h.change for h in admin.history(rule.id)] == ["create", "update"]
        with pytest.raises(NotFound):
            admin.rule("nope")
        with pytest.raises(Invalid):
            admin.add_rule(RuleDraft(type="AVOID", statement="x", when={"key": "a", "op": "bogus"}))

    with MemoryClient(server.url, robot_key, "lab", retry=FAST) as robot:
        state = {"action_type": "insert", "target_blocked_by_colors": ["red"]}
        context = robot.context("insert", state)
        assert [p.id for p in context.principles] == [rule.id]
        # The planner can check the rule locally, with the same evaluator the service uses.
        assert evaluate(context.principles[0].when, state)
        with robot.episode("1", robot="r7") as episode:
            first = episode.record("insert", False, symbolic_state=state)
            episode.record("pick", True, symbolic_state={"action_type": "pick"})
            episode.finish(True)
        assert first.rho == 1.0
        again = robot.record(
            Experience(
                client_id="r7-1-0",
                episode="1",
                step=0,
                action=Action(type="insert", text="insert"),
                outcome=Outcome(success=False),
                symbolic_state=state,
            )
        )
        assert again == first

    with MemoryClient(server.url, ADMIN, "lab") as admin:
        stored = admin.experiences()
        assert [e.client_id for e in stored] == ["r7-1-0", "r7-1-1"]
        assert admin.stats().episodes_ended == 1
        exported = admin.export()
        admin.create_space("lab2", TaskCard(name="lab2"))
        admin.space = "lab2"
        assert admin.import_rules(exported).principles == 1


def test_episode_ends_even_on_an_exception(server: Server) -> None:
    with MemoryClient(server.url, ADMIN, "lab") as client:
        client.create_space("lab", TaskCard(name="lab"))

        def jam() -> None:
            with client.episode("9") as episode:
                episode.record("pick", True)
                raise RuntimeError("the arm jammed")

        with pytest.raises(RuntimeError):
            jam()
        ended = client.stats().resonance
        assert [(e["episode"], e["success"], e["experiences"]) for e in ended] == [("9", False, 1)]


def test_async_client(server: Server) -> None:
    async def flow() -> tuple[int, float]:
        async with AsyncMemoryClient(server.url, ADMIN, "lab", retry=FAST) as client:
            await client.create_space("lab", TaskCard(name="lab"))
            assert [s.name for s in await client.list_spaces()] == ["lab"]
            rule = await client.add_rule(AVOID)
            assert [r.id for r in await client.rules()] == [rule.id]
            assert [h.change for h in await client.history(rule.id)] == ["create"]
            key = await client.create_key("planner", ["lab"])
            assert key.key is not None
            await client.revoke_key(key.id)
            items = [Experience.model_validate(e) for e in World(seed=1).episode(0)]
            results = await client.record_many(items)
            await client.end_episode("0", True)
            report = await client.consolidate()
            return len(results), report.duration_ms

    count, duration = asyncio.run(flow())
    assert count == 6
    assert duration >= 0


def test_retries_5xx_and_429_then_succeeds() -> None:
    answer = {"principles": [], "hypotheses": [], "prompt_block": "", "token_estimate": 0}
    failures = [(503, {}), (429, {"Retry-After": "0"}), (500, {})]
    with (
        flaky_server(failures, answer) as (url, seen),
        MemoryClient(url, "k", "lab", retry=FAST) as client,
    ):
        assert client.context().token_estimate == 0
    assert len(seen) == 4


def test_gives_up_after_the_last_attempt() -> None:
    with (
        flaky_server([(503, {})] * 10, {}) as (url, seen),
        MemoryClient(url, "k", "lab", retry=FAST) as client,
        pytest.raises(Unavailable),
    ):
        client.context()
    assert len(seen) == FAST.attempts


def test_connection_refused_is_unavailable() -> None:
    with (
        MemoryClient("http://127.0.0.1:9", "k", "lab", retry=FAST) as client,
        pytest.raises(Unavailable) as raised,
    ):
        client.context()
    assert raised.value.status == 0


def test_a_record_without_client_id_retried_after_a_lost_answer_is_stored_once(
    server: Server,
) -> None:
    with MemoryClient(server.url, ADMIN, "lab") as admin:
        admin.create_space("lab", TaskCard(name="lab"))
    bare = Experience(episode="1", action=Action(type="pick"), outcome=Outcome(success=True))
    with (
        lossy_proxy(server.url, lose=1) as url,
        MemoryClient(url, ADMIN, "lab", retry=FAST) as client,
    ):
        answered = client.record(bare)
        many = client.record_many([bare, bare])
    assert answered.client_id is not None
    assert len({answered.client_id, *(r.client_id for r in many)}) == 3
    with MemoryClient(server.url, ADMIN, "lab") as admin:
        assert len(admin.experiences()) == 3


def test_lists_are_read_to_their_end(server: Server, monkeypatch: pytest.MonkeyPatch) -> None:
    from physmem_client import calls

    monkeypatch.setattr(calls, "PAGE", 2)
    with MemoryClient(server.url, ADMIN, "lab", retry=FAST) as admin:
        for name in ("lab", "a", "b", "c", "d"):
            admin.create_space(name, TaskCard(name=name))
        assert sorted(s.name for s in admin.list_spaces()) == ["a", "b", "c", "d", "lab"]
        admin.record_many(
            [Experience.model_validate(e) for e in World(seed=1).episode(0)]  # six steps
        )
        assert len(admin.experiences()) == 6
        assert len(admin.experiences(limit=4)) == 6
        rule = admin.add_rule(AVOID)
        for confidence in (0.5, 0.6, 0.7, 0.8):
            rule = admin.update_rule(rule, RuleChanges(confidence=confidence))
        assert len(admin.history(rule.id)) == 5

    async def flow() -> tuple[int, int, int]:
        async with AsyncMemoryClient(server.url, ADMIN, "lab", retry=FAST) as client:
            return (
                len(await client.list_spaces()),
                len(await client.experiences()),
                len(await client.history(rule.id)),
            )

    assert asyncio.run(flow()) == (5, 6, 5)
