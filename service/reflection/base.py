"""What every drafter takes and gives."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any, Protocol


@dataclass(frozen=True, slots=True)
class Case:
    """One experience as a drafter sees it."""

    id: int
    action_type: str
    state: Mapping[str, Any]
    success: bool
    fail_tag: str | None = None
    text: str = ""
    keyframes: tuple[str, ...] = ()


@dataclass(frozen=True, slots=True)
class Draft:
    type: str
    statement: str
    actions: tuple[str, ...]
    when: dict[str, Any]
    expect: str | None
    trigger_conditions: str = ""
    evidence: str = ""
    source: str = ""
    # What the drafter saw: matching attempts whose outcome was the predicted one, and all
    # matching attempts; same for the action's attempts outside the condition.
    seen: tuple[int, int] = (0, 0)
    outside: tuple[int, int] = (0, 0)


@dataclass(frozen=True, slots=True)
class Known:
    """A rule the space already serves, as a drafter compares its candidates with it."""

    actions: tuple[str, ...]
    when: Mapping[str, Any]
    expect: str | None


@dataclass(frozen=True, slots=True)
class Brief:
    """A cluster to reflect on, with what the drafter needs to judge it and not repeat itself."""

    cluster: Sequence[Case]
    population: Sequence[Case]
    task: Mapping[str, Any]
    existing_statements: Sequence[str]
    existing_fingerprints: frozenset[str]
    limit: int
    min_support: int = 3
    min_purity: float = 0.85
    known: Sequence[Known] = ()
    # Fingerprints of rules verification refuted: the drafter looks within their conditions.
    refuted: frozenset[str] = frozenset()
    # The experiences folded into principles (not in ``population``): what refuted a rule may
    # lie among them, so a condition drafted within a refuted one is checked on them too.
    folded: Sequence[Case] = ()
    extra: Mapping[str, Any] = field(default_factory=dict)


class DraftFailed(Exception):
    """The drafter could not give a usable answer for this cluster; try it again next cycle."""

    def __init__(self, reason: str) -> None:
        super().__init__(reason)
        self.reason = reason


@dataclass(slots=True)
class Usage:
    """What a drafter spent in one cycle (zero for drafters without a model)."""

    requests: int = 0
    prompt_tokens: int = 0
    completion_tokens: int = 0
    images: int = 0
    seconds: float = 0.0
    rejected: dict[str, int] = field(default_factory=dict)
    failed: dict[str, int] = field(default_factory=dict)
    fallbacks: int = 0

    def reject(self, reason: str) -> None:
        self.rejected[reason] = self.rejected.get(reason, 0) + 1

    def fail(self, reason: str) -> None:
        self.failed[reason] = self.failed.get(reason, 0) + 1

    def as_dict(self) -> dict[str, Any]:
        return {
            "requests": self.requests,
            "prompt_tokens": self.prompt_tokens,
            "completion_tokens": self.completion_tokens,
            "images": self.images,
            "seconds": round(self.seconds, 3),
            "rejected": dict(self.rejected),
            "failed": dict(self.failed),
            "fallbacks": self.fallbacks,
        }


class Drafter(Protocol):
    name: str
    usage: Usage

    def draft(self, brief: Brief) -> list[Draft]: ...
