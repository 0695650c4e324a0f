"""Reading a model's answer strictly."""

from __future__ import annotations

from sim_harness.planners.chat import read_action

ALLOWED = ["pick up red", "pick up blue", "done"]


def test_bare_quoted_and_json_answers() -> None:
    assert read_action("pick up red", ALLOWED) == "pick up red"
    assert read_action('  "Pick up  Blue." ', ALLOWED) == "pick up blue"
    assert read_action('{"action": "done"}', ALLOWED) == "done"


def test_anything_else_is_refused() -> None:
    assert read_action("pick up green", ALLOWED) is None
    assert read_action("I would pick up red", ALLOWED) is None
    assert read_action('{"move": "done"}', ALLOWED) is None
