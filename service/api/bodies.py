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


def not_json(content_type: str | None) -> dict[str, Any] | None:
    """The error for a body sent as something else than JSON (``curl -d`` without a header
    sends a form), which FastAPI then validates as a string; None for a JSON media type."""
    if content_type is None:
        return None
    media = content_type.split(";", 1)[0].strip().lower()
    if media == "application/json" or (
        media.startswith("application/") and media.endswith("+json")
    ):
        return None
    return {
        "type": "content_type",
        "loc": ["body"],
        "msg": f"send the body as JSON with 'Content-Type: application/json', not "
        f"{content_type!r} (with curl: -H 'Content-Type: application/json')",
    }


class CheckedBodies(APIRoute):
    """The route class of every router whose operations take a JSON body."""

    def get_route_handler(self) -> Callable[[Request], Coroutine[Any, Any, Response]]:
        handle = super().get_route_handler()

        async def checked(request: Request) -> Response:
            return await handle(_CheckedRequest(request.scope, request.receive))

        return checked
