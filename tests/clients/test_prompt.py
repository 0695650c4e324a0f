"""The planner prompt composer: eight sections, the loop warning, memory from the context."""

from __future__ import annotations

from physmem_client import compose, repeated_action_warning
from physmem_client.models import Context, ServedRule
from physmem_client.prompt import SECTIONS


def _rule(tier: str, statement: str, confidence: float, type_: str = "AVOID") -> ServedRule:
    return ServedRule(
        id=statement[:4],
        tier=tier,
        type=type_,
        statement=statement,  # type: ignore[arg-type]
        actions=["insert"],
        when={},
        expect="failure",
        confidence=confidence,
        confidence_tier="HIGH",
        importance=1.0,
        score=confidence,
    )


CONTEXT = Context(
    principles=[_rule("principle", "Do not insert into a blocked slot.", 0.95)],
    hypotheses=[_rule("hypothesis", "Reorient lying bricks before inserting.", 0.5, "SEQUENCE")],
    prompt_block="",
    token_estimate=0,
)


def test_eight_sections_in_order() -> None:
    prompt = compose(
        task="Assemble the board.",
        actions={"insert": "put the held brick in"},
        state={"holding": "blue"},
        context=CONTEXT,
        guidance=["Clear blockers first."],
        last_actions=["insert blue"] * 3,
    )
    assert [title for title, _ in prompt.sections] == list(SECTIONS)
    text = prompt.text
    assert [text.index(f"## {t}") for t in SECTIONS] == sorted(
        text.index(f"## {t}") for t in SECTIONS
    )
    assert "1. [95%] [AVOID] Do not insert into a blocked slot." in text
    assert "1. [TESTING] Reorient lying bricks before inserting." in text
    assert "- holding: blue" in text
    assert prompt.token_estimate == -(-len(text) // 4)


def test_warning_only_when_repeating() -> None:
    assert repeated_action_warning(["a", "b", "a"]) == ""
    assert "3 times in a row" in repeated_action_warning(["x", "a", "a", "a"])
    assert "failed twice" in repeated_action_warning(["a", "b", "a"], [False, True, False])
    quiet = compose(task="t", actions=["a"], state="s", last_actions=["a", "b"])
    assert "## Repeated-action warning" not in quiet.text
    assert "No verified principles yet." in quiet.text
