from __future__ import annotations

from collections.abc import Collection, Mapping, Sequence
from dataclasses import dataclass
from typing import Any

from sqlalchemy import case, delete, func, or_, select, update
from sqlalchemy.orm import Session

from service.models import Experience


@dataclass(frozen=True, slots=True)
class ExperienceFilter:
    episode: str | None = None
    action_type: str | None = None
    success: bool | None = None
    folded: bool | None = None


@dataclass(frozen=True, slots=True)
class CycleRow:
    """The columns of an experience a consolidation cycle reads (loading whole rows, with
    every JSON column decoded, was most of a cycle's read)."""

    id: int
    action_type: str
    action: dict[str, Any]
    symbolic_state: dict[str, Any]
    observation: dict[str, Any]
    eventual_success: bool
    fail_tag: str | None
    surprise: bool
    rejudge: bool
    folded: bool
    recorded_episode: int
    embedding: bytes | None


_CYCLE_COLUMNS = tuple(getattr(Experience, name) for name in CycleRow.__slots__)


class ExperienceRepository:
    def __init__(self, session: Session) -> None:
        self.session = session

    def by_client_ids(self, space_id: int, client_ids: Collection[str]) -> dict[str, Experience]:
        if not client_ids:
            return {}
        rows = self.session.scalars(
            select(Experience).where(
                Experience.space_id == space_id, Experience.client_id.in_(client_ids)
            )
        )
        return {row.client_id: row for row in rows if row.client_id is not None}

    def add_all(self, experiences: Sequence[Experience]) -> None:
        self.session.add_all(experiences)
        self.session.flush()

    def page(
        self, space_id: int, where: ExperienceFilter, after: int | None, limit: int
    ) -> Sequence[Experience]:
        query = select(Experience).where(Experience.space_id == space_id)
        if where.episode is not None:
            query = query.where(Experience.episode == where.episode)
        if where.action_type is not None:
            query = query.where(Experience.action_type == where.action_type)
        if where.success is not None:
            query = query.where(Experience.success.is_(where.success))
        if where.folded is not None:
            query = query.where(Experience.folded.is_(where.folded))
        if after is not None:
            query = query.where(Experience.id > after)
        return self.session.scalars(query.order_by(Experience.id).limit(limit)).all()

    def episode_summary(self, space_id: int, episode: str) -> tuple[int, float | None]:
        count, mean = self.session.execute(
            select(func.count(Experience.id), func.avg(Experience.rho)).where(
                Experience.space_id == space_id, Experience.episode == episode
            )
        ).one()
        return int(count), None if mean is None else float(mean)

    def counts(self, space_id: int) -> tuple[int, int]:
        total, folded = self.session.execute(
            select(
                func.count(Experience.id),
                func.coalesce(func.sum(case((Experience.folded.is_(True), 1), else_=0)), 0),
            ).where(Experience.space_id == space_id)
        ).one()
        return int(total), int(folded)

    def probes(self, space_id: int) -> int:
        found = self.session.scalar(
            select(func.count(Experience.id)).where(
                Experience.space_id == space_id, Experience.probe_of.is_not(None)
            )
        )
        return int(found or 0)

    def newest_id(self, space_id: int) -> int:
        found = self.session.scalar(
            select(func.max(Experience.id)).where(Experience.space_id == space_id)
        )
        return int(found or 0)

    def newest_since(
        self, space_id: int, after: int, actions: Collection[str], before: int | None, limit: int
    ) -> list[tuple[int, str, dict[str, Any], bool]]:
        """(id, action type, symbolic state, eventual outcome) of up to ``limit`` experiences
        with ids in (after, before), newest first; only of ``actions`` unless it is empty."""
        query = select(
            Experience.id,
            Experience.action_type,
            Experience.symbolic_state,
            Experience.eventual_success,
        ).where(Experience.space_id == space_id, Experience.id > after)
        if before is not None:
            query = query.where(Experience.id < before)
        if actions:
            query = query.where(Experience.action_type.in_(sorted(actions)))
        rows = self.session.execute(query.order_by(Experience.id.desc()).limit(limit)).all()
        return [(int(i), str(a), dict(s), bool(e)) for i, a, s, e in rows]

    def for_cycle(self, space_id: int, after: int, limit: int) -> list[CycleRow]:
        """What a consolidation cycle reads: experiences newer than ``after`` (to attribute),
        every unfolded one (to cluster) and those a consequence re-judged, oldest first."""
        rows = self.session.execute(
            select(*_CYCLE_COLUMNS)
            .where(
                Experience.space_id == space_id,
                or_(
                    Experience.id > after,
                    Experience.folded.is_(False),
                    Experience.rejudge.is_(True),
                ),
            )
            .order_by(Experience.id.desc())
            .limit(limit)
        ).all()
        return [CycleRow(*row) for row in reversed(rows)]

    def folded_for(
        self, space_id: int, actions: Collection[str], before: int, limit: int
    ) -> list[CycleRow]:
        """The newest folded experiences of these action types with ids up to ``before``."""
        if not actions:
            return []
        rows = self.session.execute(
            select(*_CYCLE_COLUMNS)
            .where(
                Experience.space_id == space_id,
                Experience.folded.is_(True),
                Experience.id <= before,
                Experience.action_type.in_(sorted(actions)),
            )
            .order_by(Experience.id.desc())
            .limit(limit)
        ).all()
        return [CycleRow(*row) for row in reversed(rows)]

    def store_embeddings(self, vectors: Mapping[int, bytes]) -> None:
        """Keep state vectors computed by a cycle, so no experience is embedded twice."""
        self.session.execute(
            update(Experience).execution_options(synchronize_session=False),
            [{"id": eid, "embedding": raw} for eid, raw in vectors.items()],
        )

    def rejudged(self, space_id: int, ids: Collection[int]) -> None:
        """A cycle has taken back what it concluded from these experiences' old outcomes."""
        chunk = sorted(ids)
        for start in range(0, len(chunk), 500):
            self.session.execute(
                update(Experience)
                .where(
                    Experience.space_id == space_id, Experience.id.in_(chunk[start : start + 500])
                )
                .values(rejudge=False)
                .execution_options(synchronize_session=False)
            )

    def fold(self, space_id: int, rule_id: str, ids: Collection[int]) -> int:
        folded = 0
        chunk = sorted(ids)
        for start in range(0, len(chunk), 500):
            result = self.session.execute(
                update(Experience)
                .where(
                    Experience.space_id == space_id,
                    Experience.id.in_(chunk[start : start + 500]),
                    Experience.folded.is_(False),
                )
                .values(folded=True, folded_into=rule_id)
                .execution_options(synchronize_session=False)
            )
            folded += int(result.rowcount)  # type: ignore[attr-defined]
        return folded

    def counts_all_spaces(self) -> list[tuple[int, int]]:
        rows = self.session.execute(
            select(Experience.space_id, func.count(Experience.id)).group_by(Experience.space_id)
        )
        return [(int(space), int(count)) for space, count in rows]

    def expired_folded(self, space_id: int, recorded_before: int) -> list[int]:
        """Folded experiences recorded before episode ``recorded_before``, oldest first."""
        return list(
            self.session.scalars(
                select(Experience.id)
                .where(
                    Experience.space_id == space_id,
                    Experience.folded.is_(True),
                    Experience.recorded_episode < recorded_before,
                )
                .order_by(Experience.id)
            )
        )

    def first_to_collect(self, space_id: int, recorded_before: int, limit: int) -> list[int]:
        """Of the experiences ``expired_folded`` leaves, the ``limit`` that go first: folded,
        then failures, then successes, oldest first within each."""
        priority = case(
            (Experience.folded.is_(True), 0), (Experience.success.is_(False), 1), else_=2
        )
        return list(
            self.session.scalars(
                select(Experience.id)
                .where(
                    Experience.space_id == space_id,
                    or_(
                        Experience.folded.is_(False),
                        Experience.recorded_episode >= recorded_before,
                    ),
                )
                .order_by(priority, Experience.id)
                .limit(limit)
            )
        )

    def observations(self, ids: Collection[int]) -> list[dict[str, Any]]:
        chunk = sorted(ids)
        found: list[dict[str, Any]] = []
        for start in range(0, len(chunk), 500):
            found += self.session.scalars(
                select(Experience.observation).where(Experience.id.in_(chunk[start : start + 500]))
            )
        return found

    def delete_ids(self, ids: Collection[int]) -> int:
        if not ids:
            return 0
        deleted = 0
        chunk = list(ids)
        for start in range(0, len(chunk), 500):
            result = self.session.execute(
                delete(Experience)
                .where(Experience.id.in_(chunk[start : start + 500]))
                .execution_options(synchronize_session=False)
            )
            deleted += int(result.rowcount)  # type: ignore[attr-defined]
        return deleted
