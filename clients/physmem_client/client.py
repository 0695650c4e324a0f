"""`MemoryClient` and `AsyncMemoryClient`: one space's memory, for robots, planners and
operators."""

from __future__ import annotations

import asyncio
import time
from collections.abc import Callable, Iterator, Mapping, Sequence
from contextlib import contextmanager
from typing import Any, TypeVar

import httpx
from pydantic import BaseModel

from physmem_client import calls
from physmem_client.calls import Call, Paged
from physmem_client.episode import Episode
from physmem_client.models import (
    ApiKey,
    ConsolidationReport,
    Context,
    EpisodeEnd,
    Experience,
    ImportResult,
    RecordResult,
    Rule,
    RuleChange,
    RuleChanges,
    RuleDraft,
    Space,
    Stats,
    StoredExperience,
    TaskCard,
    Transfer,
)
from physmem_client.transport import (
    DEFAULT_TIMEOUT,
    RetryPolicy,
    exhausted,
    finish,
    request_kwargs,
    retryable,
)

T = TypeVar("T")
M = TypeVar("M", bound=BaseModel)
TIERS = {"hypothesis": "hypotheses", "principle": "principles"}


def _headers(key: str) -> dict[str, str]:
    return {"Authorization": f"Bearer {key}", "User-Agent": "physmem-client/0.1"}


class MemoryClient:
    """Blocking client. ``space`` is the space most calls act on."""

    def __init__(
        self,
        base_url: str,
        key: str,
        space: str = "",
        *,
        timeout: httpx.Timeout | float = DEFAULT_TIMEOUT,
        retry: RetryPolicy | None = None,
        transport: httpx.BaseTransport | None = None,
    ) -> None:
        self.space = space
        self.retry = retry or RetryPolicy()
        self._http = httpx.Client(
            base_url=base_url, headers=_headers(key), timeout=timeout, transport=transport
        )

    def __enter__(self) -> MemoryClient:
        return self

    def __exit__(self, *_: object) -> None:
        self.close()

    def close(self) -> None:
        self._http.close()

    def _run(self, call: Call[T]) -> T:
        response: httpx.Response | None = None
        error: Exception | None = None
        for attempt in range(self.retry.attempts):
            try:
                response, error = (
                    self._http.request(call.method, call.path, **request_kwargs(call)),
                    None,
                )
            except httpx.TransportError as raised:
                response, error = None, raised
            if not retryable(call, response, error):
                break
            if attempt + 1 < self.retry.attempts:
                after = response.headers.get("retry-after") if response is not None else None
                time.sleep(self.retry.delay(attempt, after))
        if response is not None and not retryable(call, response, None):
            return finish(call, response)
        raise exhausted(call, response, error)

    def _every(self, page: Callable[[str | None], Call[Paged[M]]]) -> list[M]:
        """Every item of a list, page after page."""
        found: list[M] = []
        cursor: str | None = None
        while True:
            items, cursor = self._run(page(cursor))
            found += items
            if cursor is None:
                return found

    # spaces
    def create_space(
        self, name: str, task: TaskCard, config: Mapping[str, Any] | None = None
    ) -> Space:
        return self._run(calls.create_space(name, task, config))

    def get_space(self, space: str | None = None) -> Space:
        return self._run(calls.get_space(space or self.space))

    def list_spaces(self) -> list[Space]:
        return self._every(calls.list_spaces)

    def configure(self, config: Mapping[str, Any], space: str | None = None) -> Space:
        return self._run(calls.configure_space(space or self.space, config))

    def delete_space(self, space: str) -> None:
        self._run(calls.delete_space(space))

    # robots
    def record(self, experience: Experience) -> RecordResult:
        return self._run(calls.record(self.space, [experience]))[0]

    def record_many(self, experiences: Sequence[Experience]) -> list[RecordResult]:
        return self._run(calls.record(self.space, experiences)) if experiences else []

    def end_episode(self, episode: str, success: bool, score: float | None = None) -> EpisodeEnd:
        return self._run(calls.end_episode(self.space, episode, success, score))

    @contextmanager
    def episode(self, episode: str, robot: str = "robot") -> Iterator[Episode]:
        """Numbers the steps, and ends the episode on the way out, also on an exception."""
        with Episode(self, episode, robot) as running:
            yield running

    # planners
    def context(
        self,
        action_type: str | None = None,
        state: Mapping[str, Any] | None = None,
        q: str | None = None,
        k: int | None = None,
    ) -> Context:
        return self._run(calls.context(self.space, action_type, state, q, k))

    def experiences(self, **filters: Any) -> list[StoredExperience]:
        """Every experience that matches ``filters``, read ``limit`` (default 500) at a time."""
        return self._every(lambda cursor: calls.experiences(self.space, cursor, **filters))

    def stats(self) -> Stats:
        return self._run(calls.stats(self.space))

    # operators
    def rules(
        self,
        tier: str = "principle",
        status: str | None = None,
        action_type: str | None = None,
        sort: str | None = None,
    ) -> list[Rule]:
        """Every rule of a tier; ``sort``: created (default), confidence, support, contradict
        or updated (the last four largest first)."""
        return self._every(
            lambda cursor: calls.rules(self.space, TIERS[tier], status, action_type, cursor, sort)
        )

    def rule(self, rule_id: str, tier: str = "principle") -> Rule:
        return self._run(calls.get_rule(self.space, TIERS[tier], rule_id))

    def add_rule(self, draft: RuleDraft, tier: str = "principle") -> Rule:
        return self._run(calls.create_rule(self.space, TIERS[tier], draft))

    def update_rule(self, rule: Rule, changes: RuleChanges) -> Rule:
        """Changes ``rule`` if nobody changed it since it was read (412 otherwise)."""
        return self._run(
            calls.update_rule(self.space, TIERS[rule.tier], rule.id, changes, rule.etag)
        )

    def delete_rule(self, rule: Rule) -> None:
        self._run(calls.delete_rule(self.space, TIERS[rule.tier], rule.id, rule.etag))

    def history(self, rule_id: str, tier: str = "principle") -> list[RuleChange]:
        return self._every(lambda cursor: calls.history(self.space, TIERS[tier], rule_id, cursor))

    def consolidate(self) -> ConsolidationReport:
        return self._run(calls.consolidate(self.space))

    def export(self, full: bool = False) -> Transfer:
        """The space's rules; ``full`` adds ids, sources and history (a backup)."""
        return self._run(calls.export(self.space, full))

    def import_rules(self, transfer: Transfer) -> ImportResult:
        return self._run(calls.import_rules(self.space, transfer))

    # admins
    def create_key(self, role: str, spaces: Sequence[str] | None = None, name: str = "") -> ApiKey:
        return self._run(calls.create_key(role, spaces, name))

    def revoke_key(self, key_id: str) -> None:
        self._run(calls.revoke_key(key_id))


class AsyncMemoryClient:
    """The same calls for asyncio code."""

    def __init__(
        self,
        base_url: str,
        key: str,
        space: str = "",
        *,
        timeout: httpx.Timeout | float = DEFAULT_TIMEOUT,
        retry: RetryPolicy | None = None,
        transport: httpx.AsyncBaseTransport | None = None,
    ) -> None:
        self.space = space
        self.retry = retry or RetryPolicy()
        self._http = httpx.AsyncClient(
            base_url=base_url, headers=_headers(key), timeout=timeout, transport=transport
        )

    async def __aenter__(self) -> AsyncMemoryClient:
        return self

    async def __aexit__(self, *_: object) -> None:
        await self.aclose()

    async def aclose(self) -> None:
        await self._http.aclose()

    async def _run(self, call: Call[T]) -> T:
        response: httpx.Response | None = None
        error: Exception | None = None
        for attempt in range(self.retry.attempts):
            try:
                response, error = (
                    await self._http.request(call.method, call.path, **request_kwargs(call)),
                    None,
                )
            except httpx.TransportError as raised:
                response, error = None, raised
            if not retryable(call, response, error):
                break
            if attempt + 1 < self.retry.attempts:
                after = response.headers.get("retry-after") if response is not None else None
                await asyncio.sleep(self.retry.delay(attempt, after))
        if response is not None and not retryable(call, response, None):
            return finish(call, response)
        raise exhausted(call, response, error)

    async def _every(self, page: Callable[[str | None], Call[Paged[M]]]) -> list[M]:
        found: list[M] = []
        cursor: str | None = None
        while True:
            items, cursor = await self._run(page(cursor))
            found += items
            if cursor is None:
                return found

    async def create_space(
        self, name: str, task: TaskCard, config: Mapping[str, Any] | None = None
    ) -> Space:
        return await self._run(calls.create_space(name, task, config))

    async def get_space(self, space: str | None = None) -> Space:
        return await self._run(calls.get_space(space or self.space))

    async def list_spaces(self) -> list[Space]:
        return await self._every(calls.list_spaces)

    async def configure(self, config: Mapping[str, Any], space: str | None = None) -> Space:
        return await self._run(calls.configure_space(space or self.space, config))

    async def delete_space(self, space: str) -> None:
        await self._run(calls.delete_space(space))

    async def experiences(self, **filters: Any) -> list[StoredExperience]:
        return await self._every(lambda cursor: calls.experiences(self.space, cursor, **filters))

    async def rules(
        self,
        tier: str = "principle",
        status: str | None = None,
        action_type: str | None = None,
        sort: str | None = None,
    ) -> list[Rule]:
        return await self._every(
            lambda cursor: calls.rules(self.space, TIERS[tier], status, action_type, cursor, sort)
        )

    async def delete_rule(self, rule: Rule) -> None:
        await self._run(calls.delete_rule(self.space, TIERS[rule.tier], rule.id, rule.etag))

    async def history(self, rule_id: str, tier: str = "principle") -> list[RuleChange]:
        return await self._every(
            lambda cursor: calls.history(self.space, TIERS[tier], rule_id, cursor)
        )

    async def create_key(
        self, role: str, spaces: Sequence[str] | None = None, name: str = ""
    ) -> ApiKey:
        return await self._run(calls.create_key(role, spaces, name))

    async def revoke_key(self, key_id: str) -> None:
        await self._run(calls.revoke_key(key_id))

    async def record(self, experience: Experience) -> RecordResult:
        return (await self._run(calls.record(self.space, [experience])))[0]

    async def record_many(self, experiences: Sequence[Experience]) -> list[RecordResult]:
        return await self._run(calls.record(self.space, experiences)) if experiences else []

    async def end_episode(
        self, episode: str, success: bool, score: float | None = None
    ) -> EpisodeEnd:
        return await self._run(calls.end_episode(self.space, episode, success, score))

    async def context(
        self,
        action_type: str | None = None,
        state: Mapping[str, Any] | None = None,
        q: str | None = None,
        k: int | None = None,
    ) -> Context:
        return await self._run(calls.context(self.space, action_type, state, q, k))

    async def rule(self, rule_id: str, tier: str = "principle") -> Rule:
        return await self._run(calls.get_rule(self.space, TIERS[tier], rule_id))

    async def add_rule(self, draft: RuleDraft, tier: str = "principle") -> Rule:
        return await self._run(calls.create_rule(self.space, TIERS[tier], draft))

    async def update_rule(self, rule: Rule, changes: RuleChanges) -> Rule:
        return await self._run(
            calls.update_rule(self.space, TIERS[rule.tier], rule.id, changes, rule.etag)
        )

    async def consolidate(self) -> ConsolidationReport:
        return await self._run(calls.consolidate(self.space))

    async def export(self, full: bool = False) -> Transfer:
        return await self._run(calls.export(self.space, full))

    async def import_rules(self, transfer: Transfer) -> ImportResult:
        return await self._run(calls.import_rules(self.space, transfer))

    async def stats(self) -> Stats:
        return await self._run(calls.stats(self.space))
