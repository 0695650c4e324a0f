"""A small client for OpenAI-compatible chat-completions endpoints.

Timeouts, retries with exponential backoff (honouring ``Retry-After``) on 429, 5xx and
transport errors, and a process-wide cap on concurrent requests per endpoint. It knows nothing
of rules: it sends messages and gives back the text, the finish reason and the token usage.
The service's `openai` drafter and a planner built on a chat model both use it.
"""

from __future__ import annotations

import threading
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any

import httpx

from service.schemas.jsontext import BadJSON, loads

RETRY_AFTER_CAP = 30.0
_RETRYABLE = frozenset({408, 409, 429, 500, 502, 503, 504})


class EndpointUnavailable(Exception):
    """The endpoint could not be reached or kept failing after every retry."""


class BadReply(Exception):
    """The endpoint answered, but not with a chat completion."""


@dataclass(frozen=True, slots=True)
class Endpoint:
    base_url: str
    model: str
    api_key: str | None = None
    timeout_seconds: float = 60.0
    max_retries: int = 2
    backoff_seconds: float = 0.5
    max_concurrency: int = 2


@dataclass(frozen=True, slots=True)
class Reply:
    text: str
    finish_reason: str
    prompt_tokens: int
    completion_tokens: int
    attempts: int


_gates: dict[tuple[str, int], threading.BoundedSemaphore] = {}
_gates_lock = threading.Lock()


def _gate(endpoint: Endpoint) -> threading.BoundedSemaphore:
    """One semaphore per endpoint and cap, shared by every space and thread of the process."""
    key = (endpoint.base_url.rstrip("/"), endpoint.max_concurrency)
    with _gates_lock:
        gate = _gates.get(key)
        if gate is None:
            gate = _gates[key] = threading.BoundedSemaphore(endpoint.max_concurrency)
        return gate


def _retry_after(response: httpx.Response) -> float | None:
    value = response.headers.get("retry-after")
    if value is None:
        return None
    try:
        return min(max(float(value), 0.0), RETRY_AFTER_CAP)
    except ValueError:
        return None


def _parse(body: Any, attempts: int) -> Reply:
    try:
        choice = body["choices"][0]
        text = choice["message"]["content"]
        usage = body.get("usage") or {}
        if not isinstance(text, str):
            raise TypeError("content is not text")
        return Reply(
            text=text,
            finish_reason=str(choice.get("finish_reason") or "stop"),
            prompt_tokens=int(usage.get("prompt_tokens", 0)),
            completion_tokens=int(usage.get("completion_tokens", 0)),
            attempts=attempts,
        )
    except (KeyError, IndexError, TypeError, ValueError, AttributeError) as error:
        raise BadReply(f"not a chat completion: {error}") from error


def complete(
    endpoint: Endpoint,
    messages: Sequence[dict[str, Any]],
    *,
    max_tokens: int,
    temperature: float,
    json_mode: bool,
    sleep: Callable[[float], None] = time.sleep,
) -> Reply:
    """One chat completion, retried; raises :class:`EndpointUnavailable` or :class:`BadReply`."""
    payload: dict[str, Any] = {
        "model": endpoint.model,
        "messages": list(messages),
        "max_tokens": max_tokens,
        "temperature": temperature,
    }
    if json_mode:
        payload["response_format"] = {"type": "json_object"}
    headers = {"Accept": "application/json"}
    if endpoint.api_key:
        headers["Authorization"] = f"Bearer {endpoint.api_key}"
    url = endpoint.base_url.rstrip("/") + "/chat/completions"
    timeout = httpx.Timeout(endpoint.timeout_seconds)
    last = "no attempt made"
    attempts = endpoint.max_retries + 1
    with httpx.Client(timeout=timeout, headers=headers) as client:
        for attempt in range(attempts):
            wait = endpoint.backoff_seconds * (2**attempt)
            try:
                with _gate(endpoint):
                    response = client.post(url, json=payload)
            except httpx.TimeoutException:
                last = f"timed out after {endpoint.timeout_seconds:g} s"
            except httpx.TransportError as error:
                last = f"transport error: {type(error).__name__}"
            else:
                if response.status_code == 200:
                    try:
                        body = loads(response.content)
                    except BadJSON as error:
                        raise BadReply(f"the endpoint's answer: {error}") from error
                    except ValueError as error:
                        raise BadReply("the endpoint's answer is not JSON") from error
                    return _parse(body, attempt + 1)
                last = f"HTTP {response.status_code}"
                if response.status_code not in _RETRYABLE:
                    raise EndpointUnavailable(f"{last} from {url}")
                wait = _retry_after(response) or wait
            if attempt + 1 < attempts:
                sleep(wait)
    raise EndpointUnavailable(f"{last} from {url} after {attempts} attempts")
