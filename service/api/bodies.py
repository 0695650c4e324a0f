"""Request bodies are parsed by service.schemas.jsontext, so a body with NaN, a NUL, a lone
surrogate or too deep a nesting is a 422 naming where, before any model or database sees it."""

from __future__ import annotations

from collections.abc import Callable, Coroutine
from typing import Any

from fastapi import HTTPException, Request, Response
from fastapi.routing import APIRoute

from service.schemas.jsontext import BadJSON, loads_body


class _CheckedRequest(Request):
    async def json(self) -> Any:
        if not hasattr(self, "_json"):
            try:
                self._json = loads_body(await self.body())
            except BadJSON as error:
                raise HTTPException(
                    422,
                    detail=[
                        {"type": "value_error", "loc": ["body", *error.path], "msg": error.message}
                    ],
                ) from None
        return self._json


def _is_json(content_type: str) -> bool:
    media = content_type.split(";", 1)[0].strip().lower()
    return media == "application/json" or (
        media.startswith("application/") and media.endswith("+json")
    )


async def _require_json(request: Request) -> None:
    """A body sent as a form (``curl -d`` without a header) is answered with what to do."""
    content_type = request.headers.get("content-type")
    if content_type is None or _is_json(content_type) or not await request.body():
        return
    raise HTTPException(
        422,
        detail=[
            {
                "type": "content_type",
                "loc": ["body"],
                "msg": f"send the body as JSON with 'Content-Type: application/json', not "
                f"{content_type!r} (with curl: -H 'Content-Type: application/json')",
            }
        ],
    )


class CheckedBodies(APIRoute):
    """The route class of every router whose operations take a JSON body."""

    def get_route_handler(self) -> Callable[[Request], Coroutine[Any, Any, Response]]:
        handle = super().get_route_handler()
        takes_body = self.body_field is not None

        async def checked(request: Request) -> Response:
            checked_request = _CheckedRequest(request.scope, request.receive)
            if takes_body:
                await _require_json(checked_request)
            return await handle(checked_request)

        return checked
