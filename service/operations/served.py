"""The rules a space serves, compiled once per revision of its rules and shared by requests.

Every change to a space's rules bumps ``spaces.rules_revision`` in the same transaction, so a
request that reads the space row knows whether its replica's copy is current.
"""

from __future__ import annotations

import threading
from collections import OrderedDict
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

from sqlalchemy.orm import Session

from service.loop.rules import RuleView, index_key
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


Slot = tuple[str, Any]


@dataclass(frozen=True)
class Snapshot:
    rules: tuple[ServedRuleData, ...]
    by_id: dict[str, ServedRuleData]
    # Rules by the action they speak about (None: about every action), split into those that
    # require some key to equal some value (indexed by their first such equality) and the rest.
    loose: dict[str | None, tuple[ServedRuleData, ...]]
    keyed: dict[str | None, dict[tuple[str, Slot], tuple[ServedRuleData, ...]]]

    def candidates(
        self, action: str | None, state: Mapping[str, Any] | None
    ) -> Sequence[ServedRuleData]:
        """A superset of the rules that can apply: the predicate still decides."""
        if action is None and state is None:
            return self.rules
        groups: list[str | None] = (
            [action, None] if action is not None else list(self.loose.keys() | self.keyed.keys())
        )
        found: list[ServedRuleData] = []
        for group in groups:
            found.extend(self.loose.get(group, ()))
            keyed = self.keyed.get(group, {})
            if state is None:
                for rules in keyed.values():
                    found.extend(rules)
                continue
            for key, value in state.items():
                slot = index_key(value)
                if slot is not None:
                    found.extend(keyed.get((key, slot), ()))
        # A rule about several actions sits in several groups: keep its first place only.
        return list({rule.id: rule for rule in found}.values())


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
    loose: dict[str | None, list[ServedRuleData]] = {}
    keyed: dict[str | None, dict[tuple[str, Slot], list[ServedRuleData]]] = {}
    for rule in data:
        for action in rule.actions or (None,):
            if rule.view.requires and not rule.view.arms:
                first = rule.view.requires[0]
                keyed.setdefault(action, {}).setdefault(first, []).append(rule)
            else:
                loose.setdefault(action, []).append(rule)
    return Snapshot(
        data,
        {r.id: r for r in data},
        {k: tuple(v) for k, v in loose.items()},
        {a: {k: tuple(v) for k, v in groups.items()} for a, groups in keyed.items()},
    )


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
