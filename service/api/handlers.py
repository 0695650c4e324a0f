"""One place that turns exceptions into JSON errors with the right status."""

from __future__ import annotations

import logging
from typing import Any

from fastapi import FastAPI, Request
from fastapi.encoders import jsonable_encoder
from fastapi.exceptions import RequestValidationError
from fastapi.responses import JSONResponse
from sqlalchemy.exc import IntegrityError, OperationalError
from starlette.exceptions import HTTPException as StarletteHTTPException

from service.api.bodies import not_json
from service.errors import DomainError, Unauthenticated
from service.schemas.experience import POST_TAGS

log = logging.getLogger("physmem.errors")


def _domain(request: Request, error: Exception) -> JSONResponse:
    assert isinstance(error, DomainError)
    headers = dict(error.headers)
    if isinstance(error, Unauthenticated):
        headers["WWW-Authenticate"] = "Bearer"
    return JSONResponse({"detail": error.detail}, status_code=error.status, headers=headers)


def _integrity(request: Request, error: Exception) -> JSONResponse:
    log.info("integrity conflict on %s %s: %s", request.method, request.url.path, error)
    return JSONResponse({"detail": "conflicts with a stored record; read it and retry"}, 409)


def _operational(request: Request, error: Exception) -> JSONResponse:
    log.warning("database unavailable on %s %s: %s", request.method, request.url.path, error)
    return JSONResponse(
        {"detail": "the database is unavailable; retry shortly"}, 503, headers={"Retry-After": "1"}
    )


def _unexpected(request: Request, error: Exception) -> JSONResponse:
    log.error("unhandled error on %s %s", request.method, request.url.path, exc_info=error)
    return JSONResponse({"detail": "internal error"}, status_code=500)


def _invalid(request: Request, error: Exception) -> JSONResponse:
    assert isinstance(error, RequestValidationError)
    errors = error.errors()
    wrong_type = not_json(request.headers.get("content-type"))
    if wrong_type is not None and any(tuple(e["loc"][:1]) == ("body",) for e in errors):
        return JSONResponse({"detail": [wrong_type]}, 422)
    return JSONResponse({"detail": jsonable_encoder([_located(e) for e in errors])}, 422)


def _located(error: Any) -> Any:
    loc = list(error.get("loc", ()))
    if loc[:1] == ["body"] and len(loc) > 1 and loc[1] in POST_TAGS:
        del loc[1]
    return {**error, "loc": loc}


def _http(request: Request, error: Exception) -> JSONResponse:
    assert isinstance(error, StarletteHTTPException)
    # A body that is not even JSON (or not UTF-8) is invalid input like any other: 422.
    status = 422 if error.status_code == 400 else error.status_code
    return JSONResponse(
        {"detail": error.detail}, status_code=status, headers=getattr(error, "headers", None)
    )


def install(app: FastAPI) -> None:
    app.add_exception_handler(StarletteHTTPException, _http)
    app.add_exception_handler(RequestValidationError, _invalid)
    app.add_exception_handler(DomainError, _domain)
    app.add_exception_handler(IntegrityError, _integrity)
    app.add_exception_handler(OperationalError, _operational)
    app.add_exception_handler(Exception, _unexpected)
