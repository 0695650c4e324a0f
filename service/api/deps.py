"""Dependencies every route shares, as Annotated aliases."""

from __future__ import annotations

from contextlib import AbstractContextManager
from dataclasses import dataclass
from typing import Annotated, Any

from fastapi import Depends, Header, Query, Request
from fastapi.concurrency import run_in_threadpool
from fastapi.security import HTTPBearer
from sqlalchemy.orm import Session

from service.api.middleware import KEY_ID
from service.auth import Principal
from service.db.session import Database
from service.errors import TooManyRequests, Unauthenticated
from service.jobs.consolidation import Consolidator
from service.metrics import Metrics
from service.operations.keys import Authenticator
from service.operations.served import ServedCache, SpaceHeads
from service.ratelimit import RateLimiter, retry_after_header
from service.reflection.endpoints import EndpointPolicy
from service.schemas.common import ErrorBody
from service.settings import Settings
from service.storage.keyframes import KeyframeStore


@dataclass
class Runtime:
    """What the app holds for its lifetime, built in create_app."""

    settings: Settings
    database: Database
    authenticator: Authenticator
    metrics: Metrics
    consolidator: Consolidator
    limiter: RateLimiter
    # Failed authentications per client address, spent before a key is looked up.
    failures: RateLimiter
    served: ServedCache
    heads: SpaceHeads
    keyframes: KeyframeStore
    head_revision: str | None
    endpoints: EndpointPolicy


# The dependencies below are ``async def`` on purpose: FastAPI runs a plain ``def`` dependency
# in the thread pool, and each such hop costs about as much as a whole /healthz answer. None of
# them blocks; the one that may touch the database (a key not in the cache) hops explicitly.


def runtime_of(request: Request) -> Runtime:
    found: Runtime = request.app.state.runtime
    return found


async def runtime(request: Request) -> Runtime:
    return runtime_of(request)


RuntimeDep = Annotated[Runtime, Depends(runtime)]

_READS = frozenset({"GET", "HEAD", "OPTIONS"})


class UnitOfWork:
    """A request's transaction, opened and committed inside the route, on the route's thread.

    A write commits when the ``with`` block ends, so an answer is only ever sent for a
    committed write. Keeping the transaction inside the route matters under load: a dependency
    that committed after the route returned would need another worker thread to do so, while
    every worker could be waiting for the lock that transaction holds.
    """

    def __init__(self, database: Database, write: bool) -> None:
        self._database = database
        self._write = write
        self._scope: AbstractContextManager[Session] | None = None

    def __enter__(self) -> Session:
        self._scope = self._database.unit_of_work(write=self._write)
        return self._scope.__enter__()

    def __exit__(self, *exc: Any) -> None:
        assert self._scope is not None
        self._scope.__exit__(*exc)
        self._scope = None


async def work(request: Request, state: RuntimeDep) -> UnitOfWork:
    return UnitOfWork(state.database, write=request.method not in _READS)


WorkDep = Annotated[UnitOfWork, Depends(work)]


class KeyBearer(HTTPBearer):
    """The bearer scheme in openapi.yaml, answering with the principal the key acts as.

    One dependency, not a scheme and a dependency on it: FastAPI spends tens of microseconds
    on each dependency of a request, and the context read is answered in about a hundred.
    """

    def __init__(self) -> None:
        super().__init__(
            scheme_name="HTTPBearer",
            auto_error=False,
            description="An API key: `Authorization: Bearer <key>`",
        )

    async def __call__(self, request: Request) -> Principal:  # type: ignore[override]
        credentials = await super().__call__(request)
        state = runtime_of(request)
        secret = credentials.credentials if credentials else None
        who = state.authenticator.cached(secret)
        if who is None:
            who = await self._looked_up(request, state, secret)
        request.scope[KEY_ID] = who.key_id
        wait = state.limiter.take(who.key_id)
        if wait > 0:
            raise TooManyRequests(
                "this key is over its request rate; slow down",
                headers={"Retry-After": retry_after_header(wait)},
            )
        return who

    @staticmethod
    async def _looked_up(request: Request, state: Runtime, secret: str | None) -> Principal:
        """A key not in the cache costs a database lookup on a worker thread: an address
        that keeps guessing wrong waits before it may cost another."""
        address = request.client.host if request.client else "unknown"
        wait = state.failures.wait(address)
        if wait > 0:
            raise TooManyRequests(
                "too many failed authentications from this address; retry later",
                headers={"Retry-After": retry_after_header(wait)},
            )
        try:
            found: Principal = await run_in_threadpool(state.authenticator, secret)
        except Unauthenticated:
            state.failures.take(address)
            raise
        return found


principal = KeyBearer()

PrincipalDep = Annotated[Principal, Depends(principal)]

IfMatch = Annotated[str | None, Header(description="An ETag from a GET; 412 when stale")]
Cursor = Annotated[
    str | None, Query(max_length=512, description="next_cursor of the previous page")
]
Limit = Annotated[int, Query(ge=1, le=500)]

_MESSAGES = {
    401: "No key, or an unknown or revoked one",
    403: "The key's role or spaces do not allow this",
    404: "No such space or record",
    409: "Conflicts with what is stored",
    412: "If-Match names an old version",
    413: "Body larger than the configured limit",
    422: "The request is invalid; detail says where",
    429: "The key, or an address that failed to authenticate, is over its rate; see Retry-After",
    503: "The database is unavailable",
}


def errors(*codes: int) -> dict[int | str, dict[str, Any]]:
    """The error responses a route declares, so openapi.yaml tells clients the truth."""
    return {c: {"model": ErrorBody, "description": _MESSAGES[c]} for c in (401, 422, 429, *codes)}
