from __future__ import annotations

from collections.abc import Sequence

from sqlalchemy import select
from sqlalchemy.orm import Session

from service.models import ApiKey


class KeyRepository:
    def __init__(self, session: Session) -> None:
        self.session = session

    def by_digest(self, digest: str) -> ApiKey | None:
        return self.session.scalars(
            select(ApiKey).where(ApiKey.digest == digest, ApiKey.revoked_at.is_(None))
        ).one_or_none()

    def get(self, key_id: str) -> ApiKey | None:
        return self.session.get(ApiKey, key_id)

    def page(self, after: str | None, limit: int) -> Sequence[ApiKey]:
        query = select(ApiKey).where(ApiKey.revoked_at.is_(None)).order_by(ApiKey.id).limit(limit)
        if after is not None:
            query = query.where(ApiKey.id > after)
        return self.session.scalars(query).all()

    def any_admin(self) -> bool:
        found = self.session.scalar(
            select(ApiKey.id).where(ApiKey.role == "admin", ApiKey.revoked_at.is_(None)).limit(1)
        )
        return found is not None

    def add(self, key: ApiKey) -> ApiKey:
        self.session.add(key)
        self.session.flush()
        return key
