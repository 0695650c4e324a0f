"""A synthetic task with hidden rules, for tests that check what the loop learns.

Hidden physics: an insert fails while anything blocks the slot (unless the world has flipped)
and fails while the brick lies on its side; reorient always works; pick works 95% of the time.
`color` and `progress` are distractors that decide nothing.
"""

from __future__ import annotations

import random
from dataclasses import dataclass
from typing import Any

BLOCKED_RULE = "target_blocked_by_colors"
LYING_RULE = "lying"


@dataclass
class World:
    seed: int = 0
    blocking_matters: bool = True

    def __post_init__(self) -> None:
        self.rng = random.Random(self.seed)

    def episode(self, number: int, steps: int = 6) -> list[dict[str, Any]]:
        rng = self.rng
        items = []
        for step in range(steps):
            action = rng.choice(["pick", "insert", "insert", "reorient"])
            blocked = rng.sample(["green", "red", "blue", "pink"], rng.choice([0, 0, 1, 2]))
            lying = rng.random() < 0.3
            state = {
                "action_type": action,
                "target_blocked_by_colors": blocked,
                "lying": lying,
                "color": rng.choice(["red", "blue", "green"]),
                "progress": rng.choice([0.0, 0.25, 0.5, 0.75]),
            }
            if action == "insert":
                success = not (blocked and self.blocking_matters) and not lying
            elif action == "reorient":
                success = True
            else:
                success = rng.random() < 0.95
            items.append(
                {
                    "client_id": f"ep{number}-s{step}",
                    "episode": str(number),
                    "step": step,
                    "action": {"type": action, "text": f"{action}"},
                    "outcome": {"success": success},
                    "symbolic_state": state,
                }
            )
        return items


def true_rule(rule: dict[str, Any], blocking_matters: bool = True) -> bool:
    """Whether a served rule is one of the world's hidden rules, in a general form."""
    when = rule["when"]
    if rule["actions"] != ["insert"] or rule["expect"] != "failure":
        return False
    if when == {"key": LYING_RULE, "op": "eq", "value": True}:
        return True
    return blocking_matters and when == {"key": BLOCKED_RULE, "op": "nonempty"}


def truth(rule: dict[str, Any], blocking_matters: bool = True, samples: int = 3000) -> float:
    """How often a rule's prediction is right over states drawn like the world's: the share
    of matching attempts whose expected outcome agrees with the rule (1.0 for a true rule)."""
    from physmem_client.predicates import evaluate

    rng = random.Random(12345)
    agree = matched = 0.0
    for _ in range(samples):
        action = rng.choice(rule["actions"] or ["pick", "insert", "reorient"])
        state = {
            "action_type": action,
            "target_blocked_by_colors": rng.sample(
                ["green", "red", "blue", "pink"], rng.choice([0, 0, 1, 2])
            ),
            "lying": rng.random() < 0.3,
            "color": rng.choice(["red", "blue", "green"]),
            "progress": rng.choice([0.0, 0.25, 0.5, 0.75]),
        }
        if not evaluate(rule["when"], state):
            continue
        if action == "insert":
            p_success = float(
                not (state["target_blocked_by_colors"] and blocking_matters) and not state["lying"]
            )
        elif action == "reorient":
            p_success = 1.0
        else:
            p_success = 0.95
        matched += 1
        agree += p_success if rule["expect"] == "success" else 1.0 - p_success
    return agree / matched if matched else 1.0


def contradicts_blocking(items: list[dict[str, Any]]) -> int:
    """Attempts that contradict "insert fails while blocked" once blocking stops mattering."""
    return sum(
        1
        for i in items
        if i["action"]["type"] == "insert"
        and i["symbolic_state"]["target_blocked_by_colors"]
        and not i["symbolic_state"]["lying"]
    )


def play(
    client: Any,
    space: str,
    world: World,
    number: int,
    consolidate: bool = True,
    items: list[dict[str, Any]] | None = None,
) -> Any:
    """Record one episode of the world, end it, and (optionally) consolidate."""
    items = world.episode(number) if items is None else items
    answer = client.post(f"/v1/spaces/{space}/experiences", json={"experiences": items})
    assert answer.status_code in (200, 201), answer.text
    ended = client.post(f"/v1/spaces/{space}/episodes/{number}/end", json={"success": True})
    assert ended.status_code == 200, ended.text
    if consolidate:
        report = client.post(f"/v1/spaces/{space}/consolidate")
        assert report.status_code == 200, report.text
        return report.json()
    return None


def served_principles(client: Any, space: str) -> list[dict[str, Any]]:
    answer = client.get(f"/v1/spaces/{space}/principles", params={"status": "active", "limit": 500})
    return list(answer.json()["items"])


BLOCKED_STATE = {
    "action_type": "insert",
    "target_blocked_by_colors": ["red"],
    "lying": False,
    "color": "red",
    "progress": 0.5,
}


def serves_blocked_rule(client: Any, space: str) -> bool:
    """Whether the planner, about to insert into a blocked slot, is told a principle that
    predicts failure for it."""
    import json

    context = client.get(
        f"/v1/spaces/{space}/context",
        params={"action_type": "insert", "state": json.dumps(BLOCKED_STATE)},
    ).json()
    return any(p["expect"] == "failure" for p in context["principles"])
