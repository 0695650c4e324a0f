from __future__ import annotations

from collections.abc import Collection, Sequence
from dataclasses import dataclass
from typing import Any

from sqlalchemy import case, func, insert, select, update
from sqlalchemy.orm import Session

from service.models import Consequence, Experience


@dataclass(frozen=True, slots=True)
class EpisodeRow:
    """What hindsight needs of an experience already stored in an episode."""

    id: int
    client_id: str | None
    episode: str
    action_type: str
    action_args: dict[str, Any]
    state: dict[str, Any]
    success: bool
    eventual_success: bool
    active_rules: tuple[str, ...]
    surprise: bool


class ConsequenceRepository:
    def __init__(self, session: Session) -> None:
        self.session = session

    def episode_rows(self, space_id: int, episodes: Collection[str]) -> list[EpisodeRow]:
        """Every stored experience of these episodes, oldest first."""
        if not episodes:
            return []
        rows = self.session.execute(
            select(
                Experience.id,
                Experience.client_id,
                Experience.episode,
                Experience.action_type,
                Experience.action,
                Experience.symbolic_state,
                Experience.success,
                Experience.eventual_success,
                Experience.active_rules,
                Experience.surprise,
            )
            .where(Experience.space_id == space_id, Experience.episode.in_(list(episodes)))
            .order_by(Experience.id)
        )
        return [
            EpisodeRow(
                id=int(row.id),
                client_id=row.client_id,
                episode=row.episode,
                action_type=row.action_type,
                action_args=dict((row.action or {}).get("args") or {}),
                state=dict(row.symbolic_state or {}),
                success=bool(row.success),
                eventual_success=bool(row.eventual_success),
                active_rules=tuple(row.active_rules or ()),
                surprise=bool(row.surprise),
            )
            for row in rows
        ]

    def causes_of(self, effect_ids: Collection[int]) -> list[tuple[int, int]]:
        """(effect, cause) pairs for these effects, undo links included."""
        return [(e, c) for e, c, _ in self.links_of(Consequence.effect_id, effect_ids)]

    def links_of(self, column: Any, ids: Collection[int]) -> list[tuple[int, int, bool]]:
        """(effect, cause, undoes) for the links whose ``column`` is one of ``ids``."""
        found: list[tuple[int, int, bool]] = []
        chunk = sorted(ids)
        for start in range(0, len(chunk), 500):
            rows = self.session.execute(
                select(Consequence.effect_id, Consequence.cause_id, Consequence.undoes).where(
                    column.in_(chunk[start : start + 500])
                )
            )
            found.extend((int(effect), int(cause), bool(undo)) for effect, cause, undo in rows)
        return found

    def add_all(self, rows: Sequence[dict[str, Any]]) -> None:
        if rows:
            self.session.execute(insert(Consequence), list(rows))

    def turned_out(self, changes: Sequence[dict[str, Any]]) -> None:
        """Experiences whose eventual outcome became a failure: their new ``rho`` and
        ``surprise``, and a mark for the next cycle to re-judge them."""
        if changes:
            self.session.execute(
                update(Experience).execution_options(synchronize_session=False),
                [{**change, "eventual_success": False, "rejudge": True} for change in changes],
            )

    def counts(self, space_id: int) -> tuple[int, int]:
        """(links, of which inferred by the service)."""
        total, inferred = self.session.execute(
            select(
                func.count(Consequence.id),
                func.coalesce(func.sum(case((Consequence.inferred.is_(True), 1), else_=0)), 0),
            ).where(Consequence.space_id == space_id)
        ).one()
        return int(total), int(inferred)
