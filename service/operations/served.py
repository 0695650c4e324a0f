"""The rules a space serves, compiled once per revision of its rules and shared by requests.

Every change to a space's rules bumps ``spaces.rules_revision`` in the same transaction, so a
request that reads the space row knows whether its replica's copy is current.
"""

from __future__ import annotations

import threading
from collections import OrderedDict
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

from sqlalchemy.orm import Session

from service.loop.rules import RuleView
from service.models import Rule, Space
from service.operations.rules import view
from service.repositories.rules import RuleRepository


@dataclass(frozen=True, slots=True)
class ServedRuleData:
    """What requests need of a served rule, detached from the database."""

    id: str
    tier: str
    type: str
    statement: str
    actions: tuple[str, ...]
    when: dict[str, Any]
    expect: str | None
    confidence: float
    importance: float
    pinned: bool
    reinforced_episode: int
    recent: tuple[bool, ...]
    view: RuleView


@dataclass(frozen=True)
class Snapshot:
    rules: tuple[ServedRuleData, ...]
    by_id: dict[str, ServedRuleData]
    # Rules by the action they speak about; rules about every action are under None.
    by_action: dict[str | None, tuple[ServedRuleData, ...]]

    def for_action(self, action: str | None) -> Sequence[ServedRuleData]:
        if action is None:
            return self.rules
        return (*self.by_action.get(action, ()), *self.by_action.get(None, ()))


def _data(rule: Rule) -> ServedRuleData:
    return ServedRuleData(
        id=rule.id,
        tier=rule.tier,
        type=rule.type,
        statement=rule.statement,
        actions=tuple(rule.actions),
        when=rule.when,
        expect=rule.expect,
        confidence=rule.confidence,
        importance=rule.importance,
        pinned=rule.pinned,
        reinforced_episode=rule.reinforced_episode,
        recent=tuple(bool(x) for x in rule.recent),
        view=view(rule),
    )


def build(rules: Sequence[Rule]) -> Snapshot:
    data = tuple(_data(r) for r in rules)
    by_action: dict[str | None, list[ServedRuleData]] = {}
    for rule in data:
        for action in rule.actions or (None,):
            by_action.setdefault(action, []).append(rule)
    return Snapshot(data, {r.id: r for r in data}, {k: tuple(v) for k, v in by_action.items()})


class ServedCache:
    """A few spaces' snapshots, least recently used out first."""

    def __init__(self, spaces: int = 256) -> None:
        self._spaces = spaces
        self._entries: OrderedDict[int, tuple[int, Snapshot]] = OrderedDict()
        self._lock = threading.Lock()

    def get(self, session: Session, space: Space) -> Snapshot:
        with self._lock:
            entry = self._entries.get(space.id)
            if entry is not None and entry[0] == space.rules_revision:
                self._entries.move_to_end(space.id)
                return entry[1]
        snapshot = build(RuleRepository(session).served(space.id))
        with self._lock:
            self._entries[space.id] = (space.rules_revision, snapshot)
            self._entries.move_to_end(space.id)
            while len(self._entries) > self._spaces:
                self._entries.popitem(last=False)
        return snapshot
