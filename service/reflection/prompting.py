"""The reflection prompt: what a language model sees of a cluster, and the reply it must give."""

from __future__ import annotations

import base64
import json
from collections import Counter
from collections.abc import Mapping, Sequence
from typing import Any

from service.reflection.base import Brief, Case
from service.reflection.parsing import Vocabulary

MAX_KNOWN_RULES = 40
MAX_KEYS = 40

SYSTEM = """\
You help a robot learn the physics of its task from its own attempts. You receive a group of \
similar attempts (the robot's symbolic state, the action it took, and whether it worked) and \
propose hypotheses: short rules that later attempts can confirm or refute. A hypothesis is kept \
only if the robot's next attempts agree with it, so prefer one general, checkable condition \
over a list of particulars, and never propose a rule that is already known.

Answer with one JSON object and nothing else:
{"hypotheses": [
  {"type": "AVOID" | "PREFER" | "SEQUENCE" | "GENERAL",
   "statement": "one sentence a planner can follow",
   "trigger_conditions": "when it applies, in words",
   "evidence": "what in the attempts supports it",
   "actions": ["<action type>", ...],
   "when": <predicate over the symbolic state>,
   "expect": "failure" | "success"}
]}

AVOID and SEQUENCE expect failure, PREFER expects success, GENERAL has no expect.
A predicate is {"all": [P, ...]}, {"any": [P, ...]}, {"not": P}, or a condition
{"key": K, "op": OP, "value": V} with OP one of eq, ne, in, not_in, lt, le, gt, ge,
contains, empty, nonempty, exists (empty, nonempty and exists take no value).
Use only the state keys and action types listed; a rule naming anything else is discarded.
Return {"hypotheses": []} when the attempts show nothing new."""


def _share(part: int, whole: int) -> str:
    return f"{part}/{whole} ({100 * part / whole:.0f}%)" if whole else "0"


def _shared_properties(cluster: Sequence[Case]) -> dict[str, Any]:
    first = cluster[0].state
    shared: dict[str, Any] = {}
    for key, value in first.items():
        if all(case.state.get(key, object()) == value for case in cluster[1:]):
            shared[key] = value
    return shared


def samples(cluster: Sequence[Case], count: int) -> list[Case]:
    """Up to ``count`` members, failures and successes interleaved, first seen first."""
    failures = [c for c in cluster if not c.success]
    successes = [c for c in cluster if c.success]
    picked: list[Case] = []
    while len(picked) < count and (failures or successes):
        if failures:
            picked.append(failures.pop(0))
        if successes and len(picked) < count:
            picked.append(successes.pop(0))
    return picked


def _statistics(cluster: Sequence[Case]) -> str:
    actions = Counter(c.action_type for c in cluster)
    tags = Counter(c.fail_tag for c in cluster if not c.success and c.fail_tag)
    lines = [
        f"- attempts: {len(cluster)}",
        "- actions: " + ", ".join(f"{a} x{n}" for a, n in actions.most_common()),
        f"- succeeded: {_share(sum(c.success for c in cluster), len(cluster))}",
    ]
    if tags:
        lines.append("- failure tags: " + ", ".join(f"{t} x{n}" for t, n in tags.most_common()))
    shared = _shared_properties(cluster)
    if shared:
        lines.append("- shared by all: " + json.dumps(shared, sort_keys=True, default=str))
    return "\n".join(lines)


def _sample_lines(picked: Sequence[Case]) -> str:
    lines = []
    for number, case in enumerate(picked, 1):
        outcome = "succeeded" if case.success else f"failed ({case.fail_tag or 'no tag'})"
        said = f' "{case.text}"' if case.text else ""
        state = json.dumps(case.state, sort_keys=True, default=str)
        lines.append(f"{number}. {case.action_type}{said} {outcome}; state: {state}")
    return "\n".join(lines)


def _vocabulary_lines(vocabulary: Vocabulary) -> str:
    lines = []
    for key in sorted(vocabulary.kinds)[:MAX_KEYS]:
        kinds = "/".join(sorted(vocabulary.kinds[key]))
        values = ", ".join(json.dumps(v, default=str) for v in vocabulary.values.get(key, ()))
        lines.append(f"- {key} ({kinds}): {values}")
    return "\n".join(lines)


def _task_lines(task: Mapping[str, Any]) -> str:
    lines = [f"Task: {task.get('name', 'unnamed')}"]
    if task.get("description"):
        lines.append(str(task["description"]))
    if task.get("key_properties"):
        lines.append("Properties that matter: " + ", ".join(map(str, task["key_properties"])))
    return "\n".join(lines)


def user_text(brief: Brief, vocabulary: Vocabulary, picked: Sequence[Case]) -> str:
    known = list(brief.existing_statements)[-MAX_KNOWN_RULES:]
    parts = [
        _task_lines(brief.task),
        "Action types: " + ", ".join(sorted(vocabulary.actions)),
        "## This group of attempts\n" + _statistics(brief.cluster),
        "## Examples\n" + _sample_lines(picked),
        "## State keys and values seen\n" + _vocabulary_lines(vocabulary),
        "## Already known (do not repeat)\n" + ("\n".join(f"- {s}" for s in known) or "- none"),
        f"Propose at most {brief.limit} hypotheses.",
    ]
    return "\n\n".join(parts)


def image_part(media_type: str, data: bytes) -> dict[str, Any]:
    url = f"data:{media_type};base64,{base64.b64encode(data).decode()}"
    return {"type": "image_url", "image_url": {"url": url}}


def messages(text: str, images: Sequence[dict[str, Any]] = ()) -> list[dict[str, Any]]:
    content: str | list[dict[str, Any]] = text
    if images:
        content = [{"type": "text", "text": text}, *images]
    return [{"role": "system", "content": SYSTEM}, {"role": "user", "content": content}]
