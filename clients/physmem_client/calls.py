"""Each endpoint once: the request to send and how to read the answer. The sync and async
clients only differ in how they send."""

from __future__ import annotations

import json
import uuid
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any, Generic, TypeVar
from urllib.parse import quote

import httpx
from pydantic import BaseModel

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

T = TypeVar("T")
M = TypeVar("M", bound=BaseModel)

PAGE = 500  # items per page when a list is read to its end
Paged = tuple[list[M], str | None]


@dataclass(frozen=True)
class Call(Generic[T]):
    method: str
    path: str
    parse: Callable[[httpx.Response], T]
    params: Mapping[str, Any] | None = None
    body: Any = None
    headers: Mapping[str, str] = field(default_factory=dict)
    # Safe to send again after a lost answer: reads, and writes the service deduplicates.
    retry_safe: bool = True


def _nothing(_: httpx.Response) -> None:
    return None


def _one(model: type[M]) -> Callable[[httpx.Response], M]:
    return lambda response: model.model_validate(response.json())


def _items(model: type[M]) -> Callable[[httpx.Response], list[M]]:
    return lambda response: [model.model_validate(i) for i in response.json()["items"]]


def _page(model: type[M]) -> Callable[[httpx.Response], Paged[M]]:
    def parse(response: httpx.Response) -> Paged[M]:
        body = response.json()
        return [model.model_validate(i) for i in body["items"]], body["next_cursor"]

    return parse


def _paging(cursor: str | None, limit: int | None = None) -> dict[str, Any]:
    return {"limit": limit or PAGE, **({"cursor": cursor} if cursor else {})}


def _rule(response: httpx.Response) -> Rule:
    rule = Rule.model_validate(response.json())
    rule.etag = response.headers.get("etag")
    return rule


def _dump(model: Any) -> Any:
    return model.model_dump(mode="json", exclude_none=True)


def _space(space: str) -> str:
    return "/v1/spaces/" + quote(space, safe="")


def create_space(name: str, task: TaskCard, config: Mapping[str, Any] | None) -> Call[Space]:
    body = {"name": name, "task": _dump(task), "config": dict(config or {})}
    return Call("POST", "/v1/spaces", _one(Space), body=body, retry_safe=False)


def get_space(space: str) -> Call[Space]:
    return Call("GET", _space(space), _one(Space))


def list_spaces(cursor: str | None) -> Call[Paged[Space]]:
    return Call("GET", "/v1/spaces", _page(Space), params=_paging(cursor))


def configure_space(space: str, config: Mapping[str, Any]) -> Call[Space]:
    return Call("PATCH", _space(space), _one(Space), body={"config": dict(config)})


def delete_space(space: str) -> Call[None]:
    return Call("DELETE", _space(space), _nothing)


def _identified(experience: Experience) -> Experience:
    """An experience without a client_id gets one here, once: every retry of this call sends
    the same id, so a write whose answer was lost is not stored twice."""
    if experience.client_id is not None:
        return experience
    return experience.model_copy(update={"client_id": f"client-{uuid.uuid4().hex}"})


def record(space: str, experiences: Sequence[Experience]) -> Call[list[RecordResult]]:
    experiences = [_identified(e) for e in experiences]
    if len(experiences) == 1:
        return Call(
            "POST",
            _space(space) + "/experiences",
            lambda r: [RecordResult.model_validate(r.json())],
            body=_dump(experiences[0]),
        )
    return Call(
        "POST",
        _space(space) + "/experiences",
        _items(RecordResult),
        body={"experiences": [_dump(e) for e in experiences]},
    )


def experiences(space: str, cursor: str | None, **filters: Any) -> Call[Paged[StoredExperience]]:
    params = {k: v for k, v in filters.items() if v is not None and k != "cursor"}
    params.update(_paging(cursor, params.pop("limit", None)))
    return Call("GET", _space(space) + "/experiences", _page(StoredExperience), params=params)


def end_episode(space: str, episode: str, success: bool, score: float | None) -> Call[EpisodeEnd]:
    body: dict[str, Any] = {"success": success}
    if score is not None:
        body["score"] = score
    path = f"{_space(space)}/episodes/{quote(episode, safe='')}/end"
    return Call("POST", path, _one(EpisodeEnd), body=body)


def context(
    space: str,
    action_type: str | None,
    state: Mapping[str, Any] | None,
    q: str | None,
    k: int | None,
) -> Call[Context]:
    params: dict[str, Any] = {}
    if action_type is not None:
        params["action_type"] = action_type
    if state is not None:
        params["state"] = json.dumps(dict(state), separators=(",", ":"))
    if q is not None:
        params["q"] = q
    if k is not None:
        params["k"] = k
    return Call("GET", _space(space) + "/context", _one(Context), params=params)


def consolidate(space: str) -> Call[ConsolidationReport]:
    return Call("POST", _space(space) + "/consolidate", _one(ConsolidationReport))


def rules(
    space: str,
    tier: str,
    status: str | None,
    action_type: str | None,
    cursor: str | None,
    sort: str | None = None,
) -> Call[Paged[Rule]]:
    wanted = {"status": status, "action_type": action_type, "sort": sort}
    params = {k: v for k, v in wanted.items() if v}
    return Call("GET", f"{_space(space)}/{tier}", _page(Rule), params={**params, **_paging(cursor)})


def get_rule(space: str, tier: str, rule_id: str) -> Call[Rule]:
    return Call("GET", f"{_space(space)}/{tier}/{quote(rule_id, safe='')}", _rule)


def create_rule(space: str, tier: str, draft: RuleDraft) -> Call[Rule]:
    return Call("POST", f"{_space(space)}/{tier}", _rule, body=_dump(draft), retry_safe=False)


def update_rule(
    space: str, tier: str, rule_id: str, changes: RuleChanges, etag: str | None
) -> Call[Rule]:
    headers = {"If-Match": etag} if etag else {}
    body = changes.model_dump(mode="json", exclude_unset=True)
    return Call(
        "PATCH",
        f"{_space(space)}/{tier}/{quote(rule_id, safe='')}",
        _rule,
        body=body,
        headers=headers,
    )


def delete_rule(space: str, tier: str, rule_id: str, etag: str | None) -> Call[None]:
    headers = {"If-Match": etag} if etag else {}
    return Call(
        "DELETE", f"{_space(space)}/{tier}/{quote(rule_id, safe='')}", _nothing, headers=headers
    )


def history(space: str, tier: str, rule_id: str, cursor: str | None) -> Call[Paged[RuleChange]]:
    return Call(
        "GET",
        f"{_space(space)}/{tier}/{quote(rule_id, safe='')}/history",
        _page(RuleChange),
        params=_paging(cursor),
    )


def export(space: str, full: bool) -> Call[Transfer]:
    return Call("GET", _space(space) + "/export", _one(Transfer), params={"full": full})


def import_rules(space: str, transfer: Transfer) -> Call[ImportResult]:
    return Call("POST", _space(space) + "/import", _one(ImportResult), body=_dump(transfer))


def stats(space: str) -> Call[Stats]:
    return Call("GET", _space(space) + "/stats", _one(Stats))


def create_key(role: str, spaces: Sequence[str] | None, name: str) -> Call[ApiKey]:
    body = {"role": role, "spaces": list(spaces) if spaces is not None else None, "name": name}
    return Call("POST", "/v1/keys", _one(ApiKey), body=body, retry_safe=False)


def revoke_key(key_id: str) -> Call[None]:
    return Call("DELETE", f"/v1/keys/{quote(key_id, safe='')}", _nothing)
