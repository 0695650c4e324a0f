"""The rules a space serves, compiled once per revision of its rules and shared by requests.

Every change to a space's rules bumps ``spaces.rules_revision`` in the same transaction, so a
request that reads the space row knows whether its replica's copy is current.

``SpaceHeads`` keeps that row itself for a moment, so that most context reads touch no
database at all: a write through this process drops its space's row the moment it commits, and
a write through another replica is seen within ``ttl`` seconds.
"""

from __future__ import annotations

import threading
import time
from collections import OrderedDict
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, replace
from typing import Any, cast

import numpy as np
from numpy.typing import NDArray
from scipy import sparse
from sqlalchemy.orm import Session

from service.db.session import Committed
from service.embedding import hashing
from service.loop.gates import GateIndex, gates_of
from service.loop.rules import RuleView, index_key
from service.models import Rule, Space
from service.operations.probes import ProbeDesk
from service.operations.rules import view
from service.repositories.rules import SERVED, RuleRepository
from service.repositories.spaces import SpaceHead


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
    tried_episode: int = 0
    support: int = 0
    contradict: int = 0


Slot = tuple[str, Any]


class StatementVectors:
    """The rules' statements as the hashing embedder's vectors: made by the first read that
    ranks by a query, then kept for as long as the rules' revision stands."""

    def __init__(self, statements: Sequence[str]) -> None:
        self._statements = tuple(statements)
        self._vectors: sparse.csr_matrix | None = None
        self._lock = threading.Lock()

    def vectors(self) -> sparse.csr_matrix:
        # Under the lock: a read waits for the vectors rather than make them again.
        with self._lock:
            if self._vectors is None:
                self._vectors = hashing.text_vectors(self._statements)
            return self._vectors


@dataclass(frozen=True)
class Snapshot:
    rules: tuple[ServedRuleData, ...]
    by_id: dict[str, ServedRuleData]
    # Rules by the action they speak about (None: about every action), split into those that
    # require some key to equal some value (indexed by their first such equality) and the rest,
    # which a state meets through their gates (see service/loop/gates.py).
    loose: dict[str | None, tuple[ServedRuleData, ...]]
    keyed: dict[str | None, dict[tuple[str, Slot], tuple[ServedRuleData, ...]]]
    clock: int  # the space's episode clock when the rules' importance was read
    gated: dict[str | None, GateIndex]
    statements: StatementVectors  # row i is rules[i]
    rows: dict[str, int]  # a rule's row in ``rules`` and ``statements``

    def similarity(self, query: str) -> NDArray[np.float32]:
        """``hashing.similarity(query, [r.statement for r in self.rules])``, without
        vectorising the statements again."""
        return hashing.similarity_to(query, self.statements.vectors())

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
            loose = self.loose.get(group, ())
            keyed = self.keyed.get(group, {})
            if state is None:
                found.extend(loose)
                for rules in keyed.values():
                    found.extend(rules)
                continue
            if loose:
                found.extend(loose[i] for i in self.gated[group].meets(state))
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
        tried_episode=rule.tried_episode,
        support=rule.support,
        contradict=rule.contradict,
    )


def build(rules: Sequence[Rule], clock: int = 0) -> Snapshot:
    data = tuple(_data(r) for r in rules)
    return _indexed(data, clock, StatementVectors([r.statement for r in data]))


def _indexed(
    data: tuple[ServedRuleData, ...], clock: int, statements: StatementVectors
) -> Snapshot:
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
        clock,
        {k: GateIndex(gates_of(r.when) for r in v) for k, v in loose.items()},
        statements,
        {r.id: i for i, r in enumerate(data)},
    )


def patched(snapshot: Snapshot, rows: Sequence[Rule]) -> Snapshot:
    """The snapshot with ``rows`` as they are now: each in its place if it is still served,
    taken out if not, added at the end if it is new. Indexing the rules again costs a small
    part of building them (no rows to load, no predicate to compile), and the statements'
    vectors carry over when no statement changed."""
    changed = {row.id: row for row in rows}
    moved = _moved_in_place(snapshot, changed)
    if moved is not None:
        return moved
    data: list[ServedRuleData] = []
    for rule in snapshot.rules:
        row = changed.pop(rule.id, None)
        if row is None:
            data.append(rule)
        elif (row.tier, row.status) in SERVED:
            data.append(_data(row))
    data.extend(_data(row) for row in changed.values() if (row.tier, row.status) in SERVED)
    same = len(data) == len(snapshot.rules) and all(
        new.statement == old.statement for new, old in zip(data, snapshot.rules, strict=True)
    )
    statements = snapshot.statements if same else StatementVectors([r.statement for r in data])
    return _indexed(tuple(data), snapshot.clock, statements)


def _moved_in_place(snapshot: Snapshot, changed: Mapping[str, Rule]) -> Snapshot | None:
    """The patched snapshot when every changed row is still served and says the same thing
    (its condition, actions, arms and statement unchanged: a demotion, a new confidence),
    else None. Then every index keeps its positions, and only the entries are swapped."""
    fresh: dict[str, ServedRuleData] = {}
    for rule_id, row in changed.items():
        old = snapshot.by_id.get(rule_id)
        if (
            old is None
            or (row.tier, row.status) not in SERVED
            or row.when != old.when
            or tuple(row.actions) != old.actions
            or row.statement != old.statement
            or row.arms
            or old.view.arms
        ):
            return None
        fresh[rule_id] = _data(row)

    def swap(rules: Sequence[ServedRuleData]) -> tuple[ServedRuleData, ...]:
        return tuple(fresh.get(r.id, r) for r in rules)

    touched = {action for r in fresh.values() for action in (r.actions or (None,))}
    return replace(
        snapshot,
        rules=swap(snapshot.rules),
        by_id={**snapshot.by_id, **fresh},
        loose={a: swap(v) if a in touched else v for a, v in snapshot.loose.items()},
        keyed={
            a: {k: swap(v) for k, v in groups.items()} if a in touched else groups
            for a, groups in snapshot.keyed.items()
        },
    )


def _revived(snapshot: Snapshot, vitals: Mapping[str, tuple[float, int]], clock: int) -> Snapshot:
    """The snapshot with the importance and reinforcement its rules have now."""

    def current(rule: ServedRuleData) -> ServedRuleData:
        importance, episode = vitals.get(rule.id, (rule.importance, rule.reinforced_episode))
        if (importance, episode) == (rule.importance, rule.reinforced_episode):
            return rule
        return replace(rule, importance=importance, reinforced_episode=episode)

    # Same rules, same order, same statements: the vectors carry over.
    return _indexed(tuple(current(rule) for rule in snapshot.rules), clock, snapshot.statements)


# Reinforcement (an outcome every active rule anticipated) stops a principle's decay for the
# episode under way. It happens on most recorded experiences, so it does not bump the rules
# revision; a snapshot instead re-reads its rules' importance once the clock has moved this
# many episodes past it: a served importance lags the stored one by at most a few episodes
# of decay (about 2% at the default decay_gamma of 0.995).
VITALS_EPISODES = 4


class ServedCache:
    """A few spaces' snapshots, least recently used out first."""

    def __init__(self, spaces: int = 256) -> None:
        self._spaces = spaces
        self.probes = ProbeDesk()
        self._entries: OrderedDict[int, tuple[int, Snapshot]] = OrderedDict()
        self._lock = threading.Lock()
        self._building: dict[int, threading.Lock] = {}

    def _current(self, space: Space | SpaceHead) -> tuple[Snapshot | None, Snapshot | None]:
        """(a snapshot good to serve, else one whose rules are current but importance old)."""
        with self._lock:
            entry = self._entries.get(space.id)
            if entry is None or entry[0] != space.rules_revision:
                return None, None
            self._entries.move_to_end(space.id)
            snapshot = entry[1]
        if space.episodes_ended - snapshot.clock < VITALS_EPISODES:
            return snapshot, None
        return None, snapshot

    def get(self, session: Session, space: Space | SpaceHead) -> Snapshot:
        good, aged = self._current(space)
        if good is not None:
            return good
        with self._lock:
            building = self._building.setdefault(space.id, threading.Lock())
        # One build per space at a time: the others wait for it rather than repeat it.
        with building:
            good, aged = self._current(space)
            if good is not None:
                return good
            repository = RuleRepository(session)
            snapshot = (
                build(repository.served(space.id), space.episodes_ended)
                if aged is None
                else _revived(aged, repository.vitals(space.id), space.episodes_ended)
            )
            with self._lock:
                self._entries[space.id] = (space.rules_revision, snapshot)
                self._entries.move_to_end(space.id)
                while len(self._entries) > self._spaces:
                    self._entries.popitem(last=False)
        return snapshot

    def forget(self, committed: Committed) -> None:
        """Called after each commit that changed some space: drop the deleted ones (a new
        space may be given a deleted one's id), and patch the snapshots a write moved on by
        a few rows from the revision they hold."""
        with self._lock:
            for space_id in committed.deleted:
                self._entries.pop(space_id, None)
                self._building.pop(space_id, None)
                self.probes.forget(space_id)
            patches = [
                (space_id, revision, rows, self._entries[space_id][1])
                for space_id, (revision, rows) in committed.patched.items()
                if space_id in self._entries and self._entries[space_id][0] == revision - 1
            ]
        for space_id, revision, rows, snapshot in patches:
            fresh = patched(snapshot, [cast(Rule, row) for row in rows])
            with self._lock:
                entry = self._entries.get(space_id)
                if entry is not None and entry[0] == revision - 1:
                    self._entries[space_id] = (revision, fresh)

    def peek(self, space: SpaceHead) -> Snapshot | None:
        """The snapshot to serve if this process holds a current one, else None."""
        return self._current(space)[0]


@dataclass(frozen=True, slots=True)
class Ticket:
    """Taken before a space row is read: when, and how many forgets had happened by then."""

    at: float
    generation: int


class SpaceHeads:
    """Space rows by name, each kept for ``ttl`` seconds after it was read (0: never kept)."""

    def __init__(self, ttl: float, spaces: int = 1024) -> None:
        self._ttl = ttl
        self._spaces = spaces
        self._entries: dict[str, tuple[float, SpaceHead]] = {}
        self._generation = 0
        self._lock = threading.Lock()

    def fresh(self, name: str) -> SpaceHead | None:
        with self._lock:
            entry = self._entries.get(name)
        if entry is None or entry[0] < time.monotonic():
            return None
        return entry[1]

    def ticket(self) -> Ticket:
        with self._lock:
            return Ticket(time.monotonic(), self._generation)

    def keep(self, head: SpaceHead, ticket: Ticket) -> None:
        """Keep a row read after ``ticket`` was taken, unless a commit through this process
        changed some space in between: that row may predate the commit."""
        if self._ttl <= 0:
            return
        with self._lock:
            if ticket.generation != self._generation:
                return
            if len(self._entries) >= self._spaces:
                self._entries.clear()
            self._entries[head.name] = (ticket.at + self._ttl, head)

    def forget(self, committed: Committed) -> None:
        """Called after each commit that changed some space."""
        with self._lock:
            self._generation += 1
            for name in [n for n, (_, h) in self._entries.items() if h.id in committed.changed]:
                del self._entries[name]
