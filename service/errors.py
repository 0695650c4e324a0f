"""Domain errors carry their own HTTP status; one handler turns them into JSON."""

from __future__ import annotations

from typing import ClassVar


class DomainError(Exception):
    status: ClassVar[int] = 400

    def __init__(self, detail: str, headers: dict[str, str] | None = None) -> None:
        super().__init__(detail)
        self.detail = detail
        self.headers = headers or {}


class Unauthenticated(DomainError):
    status = 401


class Forbidden(DomainError):
    status = 403


class NotFound(DomainError):
    status = 404


class Conflict(DomainError):
    status = 409


class PreconditionFailed(DomainError):
    status = 412


class Invalid(DomainError):
    """Input that parses but makes no sense here (validation beyond the schema)."""

    status = 422


class TooManyRequests(DomainError):
    status = 429


class Unavailable(DomainError):
    status = 503
