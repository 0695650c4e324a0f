"""Reading a model's answer strictly."""

from __future__ import annotations

import ast
from pathlib import Path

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


def test_the_harness_reaches_the_service_only_through_the_client_library() -> None:
    root = Path(__file__).resolve().parents[2] / "sim_harness"
    for path in root.rglob("*.py"):
        for node in ast.walk(ast.parse(path.read_text())):
            names = []
            if isinstance(node, ast.Import):
                names = [alias.name for alias in node.names]
            elif isinstance(node, ast.ImportFrom) and node.module:
                names = [node.module]
            assert not [n for n in names if n.split(".")[0] == "service"], path
