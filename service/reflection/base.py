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


@dataclass(frozen=True, slots=True)
class Draft:
    type: str
    statement: str
    actions: tuple[str, ...]
    when: dict[str, Any]
    expect: str | None
    trigger_conditions: str = ""
    evidence: str = ""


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
    extra: Mapping[str, Any] = field(default_factory=dict)


class Drafter(Protocol):
    name: str

    def draft(self, brief: Brief) -> list[Draft]: ...
