"""Timeouts and retries shared by both clients.

Retried: connection failures (the request never arrived), 429 and 503 always; read timeouts
and other 5xx only for calls that are safe to repeat, which every experience write is, since
it carries a client_id the service deduplicates.

The two loops (MemoryClient._run and AsyncMemoryClient._run) stay written out rather than built
on a library. httpx's own ``HTTPTransport(retries=...)`` repeats only failed connections, at
once, and never a 429 or 503 nor after the Retry-After the service sends. `tenacity` could drive
them, but the parts that are this client's (which failures are safe to repeat for which call,
the wait the server asks for, bounded, and jitter otherwise, and whether the last answer is
returned or raised) stay here as callbacks, and the client would carry a third dependency
beside httpx and pydantic for a ten-line loop.
"""

from __future__ import annotations

import random
from dataclasses import dataclass
from typing import Any, TypeVar

import httpx

from physmem_client.calls import Call
from physmem_client.errors import Unavailable, error_for

T = TypeVar("T")

DEFAULT_TIMEOUT = httpx.Timeout(10.0, connect=3.0)


@dataclass(frozen=True)
class RetryPolicy:
    attempts: int = 5
    backoff: float = 0.2
    max_backoff: float = 5.0

    def delay(self, attempt: int, retry_after: str | None = None) -> float:
        if retry_after:
            try:
                return float(min(float(retry_after), self.max_backoff * 4))
            except ValueError:
                pass
        base = min(self.max_backoff, self.backoff * 2**attempt)
        return float(base * (0.5 + random.random() / 2))  # noqa: S311  (jitter, not crypto)


def retryable(call: Call[Any], response: httpx.Response | None, error: Exception | None) -> bool:
    if error is not None:
        if isinstance(error, httpx.ConnectError | httpx.ConnectTimeout | httpx.PoolTimeout):
            return True
        return call.retry_safe and isinstance(error, httpx.TransportError)
    assert response is not None
    if response.status_code in (429, 503):
        return True
    return call.retry_safe and response.status_code >= 500


def _error(response: httpx.Response) -> Exception:
    try:
        detail = response.json().get("detail", response.text)
    except (ValueError, AttributeError):
        detail = response.text
    return error_for(response.status_code, detail)


def finish(call: Call[T], response: httpx.Response) -> T:
    if response.status_code >= 400:
        raise _error(response)
    return call.parse(response)


def exhausted(
    call: Call[Any], response: httpx.Response | None, error: Exception | None
) -> Exception:
    """The exception for a call whose every attempt failed."""
    if response is not None:
        return _error(response)
    return Unavailable(0, f"{call.method} {call.path}: {error}")


def request_kwargs(call: Call[Any]) -> dict[str, Any]:
    kwargs: dict[str, Any] = {"params": call.params, "headers": dict(call.headers)}
    if call.body is not None:
        kwargs["json"] = call.body
    return kwargs
