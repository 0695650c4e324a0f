"""The planner's prompt in eight sections, with the memory sections filled from a context."""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

from physmem_client.models import Context, Probe, ServedRule

SECTIONS = (
    "Task",
    "Actions",
    "Strategic guidance",
    "Current state",
    "Repeated-action warning",
    "Long-term memory",
    "Working memory",
    "Action request",
)
REPEAT_AFTER = 3


def repeated_action_warning(
    last_actions: Sequence[str],
    last_outcomes: Sequence[bool] = (),
    repeat_after: int = REPEAT_AFTER,
) -> str:
    """A warning when the planner is going round in circles; empty otherwise."""
    if len(last_actions) >= repeat_after and len(set(last_actions[-repeat_after:])) == 1:
        return (
            f"You chose '{last_actions[-1]}' {repeat_after} times in a row. If it did not "
            "change the state, choose something else."
        )
    failures = [a for a, ok in zip(last_actions, last_outcomes, strict=False) if not ok]
    if len(failures) >= 2 and failures[-1] == failures[-2] and last_outcomes[-1] is False:
        return f"'{failures[-1]}' has failed twice. Change something before trying it again."
    return ""


def _principles(rules: Sequence[ServedRule]) -> str:
    if not rules:
        return "No verified principles yet."
    lines = [
        f"{n}. [{round(r.confidence * 100)}%] [{r.type}] {r.statement}"
        for n, r in enumerate(rules, 1)
    ]
    return "Verified by earlier attempts; apply them.\n" + "\n".join(lines)


def _hypotheses(rules: Sequence[ServedRule], probes: Sequence[Probe] = ()) -> str:
    parts = []
    if rules:
        lines = [f"{n}. [TESTING] {r.statement}" for n, r in enumerate(rules, 1)]
        parts.append(
            "Not yet verified; weigh them, and your choice helps test them.\n" + "\n".join(lines)
        )
    else:
        parts.append("No hypotheses under test.")
    if probes:
        lines = [
            f"{n}. Take {p.action_type} once here, though memory says: {p.statement} ({p.reason})."
            for n, p in enumerate(probes, 1)
        ]
        parts.append("Test once (to check it still holds):\n" + "\n".join(lines))
    return "\n\n".join(parts)


def _state(state: str | Mapping[str, Any]) -> str:
    if isinstance(state, str):
        return state
    return "\n".join(f"- {key}: {value}" for key, value in state.items())


@dataclass(frozen=True)
class PlannerPrompt:
    sections: tuple[tuple[str, str], ...]

    @property
    def text(self) -> str:
        return "\n\n".join(f"## {title}\n\n{body}" for title, body in self.sections if body)

    @property
    def token_estimate(self) -> int:
        return math.ceil(len(self.text) / 4)


def compose(
    *,
    task: str,
    actions: Mapping[str, str] | Sequence[str],
    state: str | Mapping[str, Any],
    context: Context | None = None,
    guidance: Sequence[str] = (),
    last_actions: Sequence[str] = (),
    last_outcomes: Sequence[bool] = (),
    request: str = "Answer with the next action only, exactly as listed above.",
) -> PlannerPrompt:
    """The eight sections of the planner prompt; memory comes from ``context``."""
    if isinstance(actions, Mapping):
        action_text = "\n".join(f"- {name}: {meaning}" for name, meaning in actions.items())
    else:
        action_text = "\n".join(f"- {name}" for name in actions)
    warning = repeated_action_warning(last_actions, last_outcomes)
    sections = (
        ("Task", task),
        ("Actions", action_text),
        ("Strategic guidance", "\n".join(f"- {g}" for g in guidance)),
        ("Current state", _state(state)),
        ("Repeated-action warning", warning),
        ("Long-term memory", _principles(context.principles if context else [])),
        (
            "Working memory",
            _hypotheses(context.hypotheses, context.probes) if context else _hypotheses([]),
        ),
        ("Action request", request),
    )
    return PlannerPrompt(sections)
