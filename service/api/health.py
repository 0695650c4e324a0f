from __future__ import annotations

from typing import Any

from fastapi import APIRouter
from fastapi.responses import JSONResponse, PlainTextResponse, Response
from sqlalchemy import text
from sqlalchemy.exc import SQLAlchemyError

from service.api.deps import PrincipalDep, RuntimeDep, errors
from service.auth import Permission
from service.db.migrate import current_revision
from service.metrics import of_spaces
from service.operations.common import require
from service.operations.gauges import gauges

router = APIRouter(tags=["operations"])


@router.get("/healthz", operation_id="healthz")
async def healthz() -> dict[str, str]:
    """The process is up. Answered on the event loop: a busy thread pool is not a dead
    process, and a liveness probe should not say it is."""
    return {"status": "ok"}


@router.get(
    "/readyz",
    operation_id="readyz",
    responses={503: {"description": "Database unreachable or not at the migration head"}},
)
def readyz(state: RuntimeDep) -> Any:
    """The database answers and its schema is at the migration head."""
    try:
        with state.database.engine.connect() as connection:
            connection.execute(text("SELECT 1"))
        revision = current_revision(state.database.engine)
    except SQLAlchemyError as error:
        return JSONResponse({"status": "unavailable", "detail": type(error).__name__}, 503)
    if revision != state.head_revision:
        return JSONResponse(
            {
                "status": "unavailable",
                "detail": f"schema at {revision}, head is "
                f"{state.head_revision}; run `physmem migrate`",
            },
            503,
        )
    return {"status": "ready", "revision": revision}


@router.get(
    "/metrics",
    operation_id="metrics",
    response_class=Response,
    responses={
        **errors(403),
        200: {"description": "Prometheus text exposition", "content": {"text/plain": {}}},
    },
)
def metrics(state: RuntimeDep, who: PrincipalDep) -> PlainTextResponse:
    """Prometheus text format: requests, latency, experiences, rules per tier. A key scoped
    to some spaces sees only the series of those spaces."""
    require(who, Permission.METRICS_READ)
    with state.database.unit_of_work(write=False) as session:
        lines = gauges(session, who.spaces)
    return PlainTextResponse(
        state.metrics.render(lines, of_spaces(who.spaces)),
        media_type="text/plain; version=0.0.4; charset=utf-8",
    )
