from __future__ import annotations

from collections.abc import Collection, Sequence
from dataclasses import dataclass
from datetime import datetime
from typing import Any

from sqlalchemy import case, select, update
from sqlalchemy.orm import Session

from service.db.session import note_changed
from service.models import Space


@dataclass(frozen=True, slots=True)
class SpaceHead:
    """What serving a context needs of a space, read without loading the ORM entity."""

    id: int
    name: str
    config: dict[str, Any]
    rules_revision: int
    episodes_ended: int
    # The newest experience a consolidation cycle has judged.
    consolidated_through: int = 0
    # Bumped by every PATCH of the space (its config among them).
    version: int = 1


_HEAD = select(
    Space.id,
    Space.name,
    Space.config,
    Space.rules_revision,
    Space.episodes_ended,
    Space.consolidated_through,
    Space.version,
)


class SpaceRepository:
    def __init__(self, session: Session) -> None:
        self.session = session

    def head(self, name: str) -> SpaceHead | None:
        row = self.session.execute(_HEAD.where(Space.name == name)).one_or_none()
        return None if row is None else SpaceHead(*row)

    def by_name(self, name: str, *, lock: bool = False) -> Space | None:
        query = select(Space).where(Space.name == name)
        if lock:
            query = query.with_for_update()
        return self.session.scalars(query).one_or_none()

    def page(self, names: Collection[str] | None, after: str | None, limit: int) -> Sequence[Space]:
        query = select(Space).order_by(Space.name).limit(limit)
        if names is not None:
            query = query.where(Space.name.in_(names))
        if after is not None:
            query = query.where(Space.name > after)
        return self.session.scalars(query).all()

    def existing(self, names: Collection[str]) -> set[str]:
        """Those of ``names`` that are spaces."""
        return set(self.session.scalars(select(Space.name).where(Space.name.in_(names))))

    def names(self) -> dict[int, str]:
        rows = self.session.execute(select(Space.id, Space.name))
        return {int(space_id): str(name) for space_id, name in rows}

    def all(self) -> Sequence[Space]:
        return self.session.scalars(select(Space).order_by(Space.name)).all()

    def add(self, space: Space) -> Space:
        self.session.add(space)
        self.session.flush()
        return space

    def delete(self, space: Space) -> None:
        note_changed(self.session, space.id, deleted=True)
        self.session.delete(space)
        self.session.flush()

    def configured(self, space_id: int) -> None:
        """The space's config or task changed (the entity itself is flushed by the caller)."""
        note_changed(self.session, space_id)

    def lock(self, space_id: int) -> None:
        """Hold the space's row until the transaction ends (PostgreSQL; SQLite serialises
        writers anyway)."""
        self.session.execute(select(Space.id).where(Space.id == space_id).with_for_update())

    def note_surprises(self, space_id: int, count: int, at: datetime) -> None:
        # An atomic increment: concurrent writers never lose each other's surprises.
        self.session.execute(
            update(Space)
            .where(Space.id == space_id)
            .values(pending_surprises=Space.pending_surprises + count, last_surprise_at=at)
        )

    def touch_rules(self, space_id: int) -> int:
        """Mark the space's rules as changed, for every replica's cache; the revision they
        are at now."""
        note_changed(self.session, space_id)
        revision = self.session.scalars(
            update(Space)
            .where(Space.id == space_id)
            .values(rules_revision=Space.rules_revision + 1)
            .returning(Space.rules_revision)
            .execution_options(synchronize_session=False)
        ).one()
        return int(revision)

    def advance_clock(self, space_id: int) -> int:
        note_changed(self.session, space_id)
        self.session.execute(
            update(Space)
            .where(Space.id == space_id)
            .values(episodes_ended=Space.episodes_ended + 1)
        )
        number = self.session.scalar(select(Space.episodes_ended).where(Space.id == space_id))
        return int(number or 0)

    def mark_consolidated(
        self,
        space_id: int,
        episode: int,
        surprises_seen: int,
        through: int,
        at: datetime,
        keep_pending: bool = False,
    ) -> None:
        """Surprises recorded while the cycle ran stay pending for the next one; with
        ``keep_pending`` (a cluster is to be tried again) at least one stays pending."""
        left = Space.pending_surprises - surprises_seen
        floor = 1 if keep_pending else 0
        self.session.execute(
            update(Space)
            .where(Space.id == space_id)
            .values(
                last_consolidated_episode=episode,
                pending_surprises=case((left < floor, floor), else_=left),
                consolidated_through=case(
                    (Space.consolidated_through > through, Space.consolidated_through),
                    else_=through,
                ),
                last_consolidated_at=at,
            )
            .execution_options(synchronize_session=False)
        )
