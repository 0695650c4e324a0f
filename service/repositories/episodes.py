from __future__ import annotations

from collections.abc import Sequence

from sqlalchemy import select
from sqlalchemy.orm import Session

from service.models import Episode


class EpisodeRepository:
    def __init__(self, session: Session) -> None:
        self.session = session

    def by_label(self, space_id: int, label: str) -> Episode | None:
        return self.session.scalars(
            select(Episode).where(Episode.space_id == space_id, Episode.label == label)
        ).one_or_none()

    def add(self, episode: Episode) -> Episode:
        self.session.add(episode)
        self.session.flush()
        return episode

    def latest(self, space_id: int, limit: int) -> Sequence[Episode]:
        rows = self.session.scalars(
            select(Episode)
            .where(Episode.space_id == space_id)
            .order_by(Episode.number.desc())
            .limit(limit)
        ).all()
        return list(reversed(rows))
