from __future__ import annotations

import secrets
import threading
import time
from dataclasses import dataclass

from sqlalchemy.orm import Session

from service.auth import Permission, Principal, digest, new_secret, same_digest
from service.db.base import utcnow
from service.db.session import Database
from service.errors import Conflict, Forbidden, Invalid, NotFound, Unauthenticated
from service.models import ApiKey
from service.operations.common import encode_cursor, require, str_cursor
from service.repositories.keys import KeyRepository
from service.repositories.spaces import SpaceRepository
from service.schemas.common import Page
from service.schemas.key import KeyCreate, KeyCreated, KeyRead

BOOTSTRAP_NAME = "bootstrap"


def read(key: ApiKey) -> KeyRead:
    return KeyRead(
        id=key.id,
        prefix=key.prefix,
        name=key.name,
        role=key.role,
        spaces=key.spaces,
        created_by=key.created_by,
        created_at=key.created_at,
    )


def _insert(
    session: Session,
    secret: str,
    role: str,
    spaces: list[str] | None,
    name: str,
    created_by: str | None,
) -> ApiKey:
    return KeyRepository(session).add(
        ApiKey(
            id="key_" + secrets.token_hex(6),
            digest=digest(secret),
            prefix=secret[:10],
            name=name,
            role=role,
            spaces=spaces,
            created_by=created_by,
        )
    )


def create(session: Session, principal: Principal | None, body: KeyCreate) -> KeyCreated:
    """A new key; ``principal`` None means the operator at the console (``physmem keys``)."""
    if principal is not None:
        require(principal, Permission.KEYS_ADMIN)
        if principal.spaces is not None and (
            body.spaces is None or not set(body.spaces) <= principal.spaces
        ):
            raise Forbidden("a key scoped to some spaces can only grant those spaces")
    if body.spaces:
        unknown = sorted(set(body.spaces) - SpaceRepository(session).existing(body.spaces))
        if unknown:
            raise Invalid(f"spaces: no space {', '.join(map(repr, unknown))}; create it first")
    secret = new_secret()
    key = _insert(
        session, secret, body.role, body.spaces, body.name, principal.key_id if principal else None
    )
    return KeyCreated(**read(key).model_dump(), key=secret)


def page(session: Session, principal: Principal, cursor: str | None, limit: int) -> Page[KeyRead]:
    require(principal, Permission.KEYS_ADMIN)
    rows = KeyRepository(session).page(str_cursor(cursor), limit + 1)
    visible = [
        k
        for k in rows
        if principal.spaces is None or (k.spaces is not None and set(k.spaces) <= principal.spaces)
    ]
    more = len(rows) > limit
    rows = rows[:limit]
    return Page[KeyRead](
        items=[read(k) for k in visible if k in rows],
        next_cursor=encode_cursor(rows[-1].id) if more else None,
    )


def revoke(session: Session, principal: Principal | None, key_id: str) -> None:
    if principal is not None:
        require(principal, Permission.KEYS_ADMIN)
    key = KeyRepository(session).get(key_id)
    if key is None or key.revoked_at is not None:
        raise NotFound(f"no key {key_id!r}")
    if principal is not None and principal.key_id == key_id:
        raise Conflict("a key cannot revoke itself; revoke it with another admin key")
    if (
        principal is not None
        and principal.spaces is not None
        and (key.spaces is None or not set(key.spaces) <= principal.spaces)
    ):
        raise Forbidden("this key may not revoke a key with a wider scope")
    key.revoked_at = utcnow()
    session.flush()


def bootstrap(session: Session, admin_secret: str | None) -> str | None:
    """Make sure an admin key exists. Returns a newly made secret to print once, else None."""
    repository = KeyRepository(session)
    if admin_secret:
        if repository.by_digest(digest(admin_secret)) is None:
            _insert(session, admin_secret, "admin", None, BOOTSTRAP_NAME, None)
        return None
    if repository.any_admin():
        return None
    secret = new_secret()
    _insert(session, secret, "admin", None, BOOTSTRAP_NAME, None)
    return secret


@dataclass(frozen=True, slots=True)
class _Cached:
    digest: str
    principal: Principal | None
    until: float


class Authenticator:
    """Turns a bearer secret into a principal. Lookups are cached for a few seconds, so a
    revoked key stops working within ``ttl`` seconds on every replica."""

    def __init__(self, database: Database, ttl: float = 2.0, size: int = 4096) -> None:
        self._database = database
        self._ttl = ttl
        self._size = size
        self._cache: dict[str, _Cached] = {}
        self._lock = threading.Lock()

    def cached(self, secret: str | None) -> Principal | None:
        """The principal from the cache alone, without touching the database; None when the
        key has to be looked up. Raises for a missing key or one known to be unknown."""
        if not secret:
            raise Unauthenticated("missing bearer key")
        wanted = digest(secret)
        with self._lock:
            hit = self._cache.get(wanted)
        if hit is None or hit.until < time.monotonic():
            return None
        return self._checked(hit, wanted)

    def __call__(self, secret: str | None) -> Principal:
        found = self.cached(secret)
        if found is not None:
            return found
        wanted = digest(secret or "")
        hit = _Cached(wanted, self._lookup(wanted), time.monotonic() + self._ttl)
        with self._lock:
            if len(self._cache) >= self._size:
                self._cache.clear()
            self._cache[wanted] = hit
        return self._checked(hit, wanted)

    @staticmethod
    def _checked(hit: _Cached, wanted: str) -> Principal:
        if hit.principal is None or not same_digest(hit.digest, wanted):
            raise Unauthenticated("unknown or revoked key")
        return hit.principal

    def forget(self) -> None:
        with self._lock:
            self._cache.clear()

    def _lookup(self, wanted: str) -> Principal | None:
        with self._database.unit_of_work(write=False) as session:
            key = KeyRepository(session).by_digest(wanted)
            if key is None:
                return None
            spaces = None if key.spaces is None else frozenset(key.spaces)
            return Principal(key_id=key.id, role=key.role, spaces=spaces)
