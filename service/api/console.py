"""The operator console at ``/console``: static files only. The page holds no data; everything it
shows comes from the REST API with the key the operator pastes, so serving it needs no key."""

from __future__ import annotations

from importlib import resources
from typing import Final

from fastapi import APIRouter
from fastapi.responses import RedirectResponse, Response

from service.errors import NotFound

router = APIRouter(include_in_schema=False)

_ASSETS: Final = {
    "index.html": "text/html; charset=utf-8",
    "console.js": "text/javascript; charset=utf-8",
    "predicate.js": "text/javascript; charset=utf-8",
    "console.css": "text/css; charset=utf-8",
}
# Same-origin scripts and styles only: no inline script, nothing from another host, no framing.
_HEADERS: Final = {
    "Content-Security-Policy": (
        "default-src 'self'; img-src 'self' data: blob:; object-src 'none'; "
        "base-uri 'none'; frame-ancestors 'none'"
    ),
    "Cache-Control": "no-cache",
    "Referrer-Policy": "no-referrer",
    "X-Content-Type-Options": "nosniff",
}


def _asset(name: str) -> Response:
    media_type = _ASSETS.get(name)
    if media_type is None:
        raise NotFound(f"no console file {name!r}")
    body = resources.files("service.console").joinpath("static", name).read_bytes()
    return Response(body, media_type=media_type, headers=_HEADERS)


@router.get("/console")
async def console_root() -> RedirectResponse:
    # Relative, so the page's relative asset URLs resolve under /console/ behind any prefix.
    return RedirectResponse("console/", status_code=308)


@router.get("/console/")
async def console_page() -> Response:
    return _asset("index.html")


@router.get("/console/{name}")
async def console_asset(name: str) -> Response:
    return _asset(name)
