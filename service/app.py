"""The FastAPI application: runtime, routers, middleware and error handlers."""

from __future__ import annotations

import gc
import logging
import sys
from collections.abc import AsyncIterator
from contextlib import asynccontextmanager
from functools import partial

import anyio.to_thread
from fastapi import FastAPI
from fastapi.middleware.cors import CORSMiddleware
from fastapi_offline import FastAPIOffline
from sqlalchemy.exc import IntegrityError

from service import __version__
from service.api import (
    console,
    experiences,
    handlers,
    health,
    keys,
    landing,
    memory,
    rules,
    spaces,
    transfer,
)
from service.api.deps import Runtime
from service.api.middleware import BodyLimit, PlainURLs, RequestMetrics
from service.db.engine import build_engine
from service.db.migrate import head_revision
from service.db.session import Database
from service.jobs import scheduler as scheduler_module
from service.jobs.consolidation import Consolidator
from service.jobs.keyframes import sweep
from service.jobs.locks import SpaceLocks
from service.metrics import Metrics
from service.operations import keys as key_operations
from service.operations.keys import Authenticator
from service.operations.served import ServedCache, SpaceHeads
from service.ratelimit import RateLimiter
from service.reflection import endpoints
from service.settings import Settings
from service.storage.keyframes import KeyframeStore

log = logging.getLogger("physmem")

DOCS_ASSETS = "/docs/assets"

DESCRIPTION = (
    "PhysMem turns what robots report into verified physical principles and serves them to a "
    "frozen planner before each decision. Every path but `/healthz` and `/readyz` takes "
    "`Authorization: Bearer <key>`."
)


def bootstrap_admin(settings: Settings) -> None:
    """Make sure an admin key exists; a newly made one is printed once."""
    secret = settings.admin_key.get_secret_value() if settings.admin_key else None
    database = Database(build_engine(settings))
    try:
        with database.unit_of_work() as session:
            created = key_operations.bootstrap(session, secret)
    except IntegrityError:
        created = None  # another worker made it at the same moment
    finally:
        database.dispose()
    if created:
        # Printed once, at the first start of an empty database; it is stored hashed.
        print(
            f"physmem: created the first admin key (shown once): {created}",
            file=sys.stderr,
            flush=True,
        )


def create_app(settings: Settings | None = None) -> FastAPI:
    settings = settings or Settings()
    database = Database(build_engine(settings))
    metrics = Metrics()
    keyframes = KeyframeStore(settings.keyframe_dir, settings.keyframe_max_bytes)
    consolidator = Consolidator(
        database, SpaceLocks(database.engine, settings.data_dir / "locks"), metrics, keyframes
    )
    heads = SpaceHeads(settings.space_cache_seconds)
    policy = endpoints.EndpointPolicy.of(settings)
    # Cycles build their drafters without the settings at hand; they obey the process's policy.
    endpoints.install(policy)
    served = ServedCache()
    database.on_commit(heads.forget)
    database.on_commit(served.forget)
    runtime = Runtime(
        settings=settings,
        database=database,
        authenticator=Authenticator(database),
        metrics=metrics,
        consolidator=consolidator,
        limiter=RateLimiter(settings.rate_limit_per_second, settings.rate_limit_burst),
        failures=RateLimiter(settings.auth_failures_per_second, settings.auth_failure_burst),
        served=served,
        heads=heads,
        keyframes=keyframes,
        head_revision=head_revision(),
        endpoints=policy,
    )

    @asynccontextmanager
    async def lifespan(app: FastAPI) -> AsyncIterator[None]:
        bootstrap_admin(settings)
        # Few threads: requests past them wait their turn on the event loop, which stays free
        # to answer context from memory, instead of every thread queueing for the one GIL.
        anyio.to_thread.current_default_thread_limiter().total_tokens = settings.worker_threads
        # What start-up made (modules, schemas, the ORM's mappers: most of the heap) lives as
        # long as the process; frozen, a full collection no longer walks it. Under load those
        # walks paused every thread for 90 to 140 ms.
        gc.collect()
        gc.freeze()
        scheduler = (
            scheduler_module.start(
                consolidator,
                settings.scheduler_tick_seconds,
                partial(sweep, database, keyframes, settings.keyframe_orphan_seconds),
                settings.keyframe_sweep_seconds,
            )
            if settings.scheduler
            else None
        )
        try:
            yield
        finally:
            if scheduler is not None:
                # A cycle cut short leaves nothing half-written: it commits once, at its end.
                scheduler.shutdown(wait=False)
            database.dispose()
            gc.unfreeze()  # an app started again in this process (tests) starts afresh

    # /docs and /redoc with their scripts and styles served from a package, not a CDN.
    app = FastAPIOffline(
        title="PhysMem",
        version=__version__,
        description=DESCRIPTION,
        lifespan=lifespan,
        static_url=DOCS_ASSETS,
    )
    app.state.runtime = runtime
    # Routes are matched in order; the planner's and the robots' paths come first.
    for router in (
        memory.router,
        experiences.router,
        health.router,
        spaces.router,
        rules.hypotheses,
        rules.principles,
        transfer.router,
        keys.router,
        landing.router,
        console.router,
    ):
        app.include_router(router)
    handlers.install(app)
    app.add_middleware(BodyLimit, limit=settings.max_body_bytes)
    app.add_middleware(PlainURLs)
    if settings.cors_origins:
        app.add_middleware(
            CORSMiddleware,
            allow_origins=settings.cors_origins,
            allow_methods=["GET", "POST", "PATCH", "DELETE"],
            allow_headers=["Authorization", "Content-Type", "If-Match"],
            expose_headers=["ETag", "Retry-After"],
        )
    app.add_middleware(RequestMetrics, metrics=metrics)
    return app
