"""Memory conditions: per-state context reads, and the reflexion baseline's reflections."""

from __future__ import annotations

from collections.abc import Iterator
from typing import Any

import pytest

from sim_harness.baselines import reflect
from sim_harness.local_service import local_service
from sim_harness.memory import Factory, PhysMem, Step

BLOCKED = {
    "action_type": "insert",
    "target_signature": "long beam",
    "holding_signature": "long beam",
    "dependencies_satisfied": True,
    "target_blocked_by_colors": ["green"],
    "remaining_pieces": ["blue", "green"],
    "progress": 0.5,
    "target_location": "hand",
    "target_orientation": "upright",
}
CLEAR = {**BLOCKED, "target_blocked_by_colors": []}


@pytest.fixture(scope="module")
def service() -> Iterator[tuple[str, str]]:
    with local_service() as running:
        yield running


def _laws(service: tuple[str, str], prefix: str) -> PhysMem:
    memory = Factory(*service, prefix).make("oracle-rules")
    assert isinstance(memory, PhysMem)
    return memory


def test_votes_come_from_the_rules_served_for_the_state(service: tuple[str, str]) -> None:
    memory = _laws(service, "votes")
    memory.begin("0")
    blocked = memory.votes("insert", "insert blue", BLOCKED)
    assert [v.expect for v in blocked] == ["failure"]
    assert blocked[0].tier == "principle"
    clear = memory.votes("insert", "insert blue", CLEAR)
    assert [v.expect for v in clear] == ["success"]  # upright, free, dependencies in
    # The planner applies what was served to the state as it reads it: a misread that hides
    # the blocker silences the warning, and cannot bring in a rule that was not served.
    assert memory.votes("insert", "insert blue", BLOCKED, seen=CLEAR) == []
    assert memory.votes("insert", "insert blue", CLEAR, seen=BLOCKED) == []
    memory.close()


def test_each_state_is_read_once_per_episode(service: tuple[str, str]) -> None:
    memory = _laws(service, "cache")
    memory.begin("0")
    for _ in range(3):
        memory.votes("insert", "insert blue", BLOCKED)
        memory.votes("insert", "insert blue", dict(reversed(BLOCKED.items())))  # same state
    assert memory.context_reads == 1
    memory.votes("reorient", "reorient blue", {**BLOCKED, "action_type": "reorient"})
    assert memory.context_reads == 2
    memory.begin("1")  # a new episode reads again: a cycle may have changed the rules
    memory.votes("insert", "insert blue", BLOCKED)
    assert memory.context_reads == 3
    memory.close()


def test_a_decision_prompt_carries_the_rules_of_its_candidates_states(
    service: tuple[str, str],
) -> None:
    memory = _laws(service, "prompt")
    memory.begin("0")
    candidates = [
        ("insert blue", BLOCKED, None),
        ("put down blue", {**BLOCKED, "action_type": "putdown"}, None),
    ]
    context = memory.decision_context(candidates)
    assert [p.statement.split(":")[0] for p in context.principles] == [
        "Do not insert a brick while another brick in the board sits above its slot"
    ]
    block = memory.prompt_text(candidates)
    assert block.startswith("## Learned Principles (Apply these!)\n\n1. [100%] [AVOID]")
    served = memory.served()
    assert [rule.tier for rule in served] == ["principle"]
    memory.close()


def _step(number: int, state: dict[str, Any], success: bool) -> Step:
    kind = str(state["action_type"])
    return Step("e", number, kind, f"{kind} blue", state, success, 0, None)


def test_a_reflection_names_the_full_condition_of_the_commonest_failure() -> None:
    lying = {**CLEAR, "target_orientation": "lying"}
    steps = [_step(0, BLOCKED, False), _step(1, lying, False), _step(2, BLOCKED, False)]
    reflection = reflect(steps, success=False)
    assert reflection is not None
    assert reflection.actions == {"insert"}
    assert reflection.expect == "failure"
    assert reflection.matches(BLOCKED)
    assert not reflection.matches(CLEAR)  # nothing above it: another condition
    assert not reflection.matches({**BLOCKED, "dependencies_satisfied": False})
    assert not reflection.matches({**BLOCKED, "target_orientation": "lying"})
    assert "with a brick above it" in reflection.text


def test_after_a_clean_success_it_keeps_the_condition_of_a_good_insert() -> None:
    reflection = reflect([_step(0, CLEAR, True)], success=True)
    assert reflection is not None
    assert reflection.expect == "success"
    assert reflection.matches(CLEAR)
    assert not reflection.matches(BLOCKED)


def test_a_step_against_a_served_principle_is_recorded_at_once_and_a_demotion_read_again(
    service: tuple[str, str],
) -> None:
    from physmem_client.models import Transfer

    memory = Factory(*service, "demote").make("physmem")
    assert isinstance(memory, PhysMem)
    law = {
        "type": "AVOID",
        "statement": "Do not insert a brick something blocks.",
        "actions": ["insert"],
        "when": {"key": "target_blocked_by_colors", "op": "nonempty"},
        "expect": "failure",
        "confidence": 0.95,
        "support": 20,
    }
    memory.client.import_rules(Transfer.model_validate({"principles": [law]}))
    memory.begin("0")
    assert [v.tier for v in memory.votes("insert", "insert blue", BLOCKED)] == ["principle"]
    memory.observe(Step("0", 0, "insert", "insert red", CLEAR, True, 0, None))
    assert len(memory.buffer) == 1  # agrees with nothing served: kept for the episode's end
    for number in range(1, 4):  # blocked bricks now go in
        memory.observe(Step("0", number, "insert", "insert blue", BLOCKED, True, 0, None))
        assert memory.buffer == []  # recorded at once, with what was buffered before it
        assert memory.demotions_seen == (1 if number == 3 else 0)
    reads = memory.context_reads
    assert memory.votes("insert", "insert blue", BLOCKED) == []  # demoted, and read again
    assert memory.context_reads == reads + 1
    memory.end("0", True)
    memory.close()
