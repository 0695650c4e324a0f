"""Which probe, if any, a context read carries (service.loop.probes says when one is due).

This replica keeps, per space, the budget of its last reads and which principles it has
offered since the space's rules last changed or a cycle last judged new experiences: one
offer per principle in between, so a probe is not repeated before a cycle has judged its
outcome (a contradicting probe is then due again at once; a confirming one goes quiet).
Replicas keep their own books.
"""

from __future__ import annotations

import threading
from collections import OrderedDict
from collections.abc import Iterable
from dataclasses import dataclass, field

from service.loop.probes import Budget, probe_reason
from service.schemas.context import Probe


@dataclass
class _Book:
    budget: Budget
    generation: tuple[int, int] = (-1, -1)
    offered: set[str] = field(default_factory=set)


@dataclass(frozen=True, slots=True)
class Candidate:
    """A served principle that applies to the read's action and state."""

    rule_id: str
    action_type: str
    statement: str
    tried_episode: int
    recent: tuple[bool, ...]


class ProbeDesk:
    def __init__(self, spaces: int = 1024) -> None:
        self._spaces = spaces
        self._books: OrderedDict[int, _Book] = OrderedDict()
        self._lock = threading.Lock()

    def offer(
        self,
        space_id: int,
        generation: tuple[int, int],
        clock: int,
        share: float,
        after_episodes: int,
        candidates: Iterable[Candidate],
    ) -> list[Probe]:
        """At most one probe for this read; the read counts toward the budget either way.
        ``generation``: the space's (rules revision, consolidation watermark)."""
        with self._lock:
            book = self._books.get(space_id)
            if book is None or book.budget.quota != Budget(share).quota:
                book = _Book(Budget(share))
                self._books[space_id] = book
                while len(self._books) > self._spaces:
                    self._books.popitem(last=False)
            self._books.move_to_end(space_id)
            if book.generation != generation:
                book.generation, book.offered = generation, set()
            chosen: Probe | None = None
            if book.budget.allows():
                for candidate in candidates:
                    if candidate.rule_id in book.offered:
                        continue
                    reason = probe_reason(
                        candidate.tried_episode, candidate.recent, clock, after_episodes
                    )
                    if reason is not None:
                        chosen = Probe(
                            rule_id=candidate.rule_id,
                            action_type=candidate.action_type,
                            statement=candidate.statement,
                            reason=reason,
                        )
                        book.offered.add(candidate.rule_id)
                        break
            book.budget.note(chosen is not None)
        return [chosen] if chosen is not None else []

    def forget(self, space_id: int) -> None:
        with self._lock:
            self._books.pop(space_id, None)
