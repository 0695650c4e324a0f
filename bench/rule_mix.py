"""The principles the load benchmarks import, and the states they ask about.

``equality``: rules of one shape, ``slot eq i`` (the equality index cuts them to one or two per
state). ``realistic``: the shapes the induction drafter writes, a third each: equality-led
conjunctions, list conditions (``contains``, ``nonempty`` with an ``ne``), and thresholds
(``gt`` / ``le``) on continuous readings, over a hundred list keys and a hundred readings.
"""

from __future__ import annotations

import random
from typing import Any

MIXES = ("equality", "realistic")
KEYS = 100


def _equality(i: int) -> dict[str, Any]:
    return {"key": "slot", "op": "eq", "value": i}


def _realistic(i: int) -> dict[str, Any]:
    kind, n = i % 3, i // 3
    if kind == 0:
        return {
            "all": [
                {"key": "slot", "op": "eq", "value": n},
                {"key": "progress", "op": "le", "value": round(0.1 + (n % 9) / 10, 1)},
            ]
        }
    if kind == 1:
        key = f"blocked_{n % KEYS}"
        if n % 2:
            return {"key": key, "op": "contains", "value": f"c{n // KEYS}"}
        return {"all": [{"key": key, "op": "nonempty"}, {"key": "slot", "op": "ne", "value": n}]}
    op = "gt" if n % 2 else "le"
    return {"key": f"reading_{n % KEYS}", "op": op, "value": round((n // KEYS) / 34, 4)}


def principles(n: int, mix: str) -> list[dict[str, Any]]:
    """``n`` AVOID principles about inserting, all different."""
    when = _equality if mix == "equality" else _realistic
    rules = [
        {
            "type": "AVOID",
            "statement": f"Avoid insert in case {i}.",
            "actions": ["insert"],
            "when": when(i),
        }
        for i in range(n - 1)
    ]
    rules.append(
        {
            "type": "AVOID",
            "statement": "Avoid insert while the slot is blocked.",
            "actions": ["insert"],
            "when": {"key": "target_blocked_by_colors", "op": "nonempty"},
        }
    )
    return rules


def state(rng: random.Random) -> dict[str, Any]:
    """A state as a robot reports it: a slot, progress, a few list keys and readings."""
    found: dict[str, Any] = {
        "action_type": "insert",
        "slot": rng.randrange(50),
        "progress": round(rng.random(), 2),
        "target_blocked_by_colors": ["red"] if rng.random() < 0.5 else [],
    }
    for _ in range(3):
        found[f"blocked_{rng.randrange(KEYS)}"] = (
            [f"c{rng.randrange(30)}"] if rng.random() < 0.7 else []
        )
        found[f"reading_{rng.randrange(KEYS)}"] = round(rng.random(), 3)
    return found


def experiences(rng: random.Random, n: int, prefix: str = "e") -> list[dict[str, Any]]:
    """``n`` inserts in states of this mix, with coin-flip outcomes, 20 to an episode."""
    return [
        {
            "client_id": f"{prefix}{i}",
            "episode": f"{prefix}{i // 20}",
            "action": {"type": "insert"},
            "outcome": {"success": rng.random() < 0.5},
            "symbolic_state": state(rng),
        }
        for i in range(n)
    ]


def filled_space(
    client: Any, space: str, count: int, mix: str, recorded: int, rng: random.Random
) -> None:
    """A new space with ``count`` principles of ``mix`` imported and ``recorded`` experiences
    (``client``: an httpx or test client authorised to create spaces)."""
    client.post("/v1/spaces", json={"name": space, "task": {"name": space}}).raise_for_status()
    rules = principles(count, mix)
    for start in range(0, len(rules), 5000):
        client.post(
            f"/v1/spaces/{space}/import", json={"principles": rules[start : start + 5000]}
        ).raise_for_status()
    for start in range(0, recorded, 1000):
        batch = experiences(rng, min(1000, recorded - start), f"e{start}-")
        client.post(
            f"/v1/spaces/{space}/experiences", json={"experiences": batch}
        ).raise_for_status()
