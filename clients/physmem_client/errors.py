"""Errors the service answers, as exceptions that carry its status and detail."""

from __future__ import annotations

from typing import Any


class PhysMemError(Exception):
    """The service answered with an error status."""

    def __init__(self, status: int, detail: Any) -> None:
        super().__init__(f"{status}: {detail}")
        self.status = status
        self.detail = detail


class Unauthorized(PhysMemError):
    """401: no key, or an unknown or revoked one."""


class Forbidden(PhysMemError):
    """403: the key's role or spaces do not allow this."""


class NotFound(PhysMemError):
    """404."""


class Conflict(PhysMemError):
    """409: for instance a client_id reused with another body."""


class PreconditionFailed(PhysMemError):
    """412: the ETag given with If-Match is stale; read again and retry."""


class TooLarge(PhysMemError):
    """413."""


class Invalid(PhysMemError):
    """422: the detail says which field."""


class Unavailable(PhysMemError):
    """5xx or 429 after every retry, or no connection at all (status 0)."""


_BY_STATUS: dict[int, type[PhysMemError]] = {
    401: Unauthorized,
    403: Forbidden,
    404: NotFound,
    409: Conflict,
    412: PreconditionFailed,
    413: TooLarge,
    422: Invalid,
}


def error_for(status: int, detail: Any) -> PhysMemError:
    if status == 429 or status >= 500:
        return Unavailable(status, detail)
    return _BY_STATUS.get(status, PhysMemError)(status, detail)
