from __future__ import annotations

from pydantic import ValidationError
from sqlalchemy.orm import Session

from service.auth import Permission, Principal
from service.errors import Conflict, Forbidden, Invalid, PreconditionFailed
from service.models import Space
from service.operations.common import (
    config_of,
    encode_cursor,
    require,
    space_for,
    str_cursor,
)
from service.reflection.endpoints import EndpointPolicy
from service.repositories.spaces import SpaceRepository
from service.schemas.common import Page
from service.schemas.space import SpaceConfig, SpaceCreate, SpaceRead, SpaceUpdate, TaskCard


def read(space: Space) -> SpaceRead:
    return SpaceRead(
        name=space.name,
        task=TaskCard.model_validate(space.task),
        config=config_of(space),
        episodes_ended=space.episodes_ended,
        pending_surprises=space.pending_surprises,
        version=space.version,
        created_at=space.created_at,
        updated_at=space.updated_at,
    )


def etag(space: Space) -> str:
    return f'"space-{space.id}.{space.version}"'


def check_if_match(if_match: str | None, current: str) -> None:
    if if_match is None:
        return
    offered = {tag.strip() for tag in if_match.split(",")}
    if "*" not in offered and current not in offered and f"W/{current}" not in offered:
        raise PreconditionFailed(f"the resource changed; its ETag is now {current}")


def create(
    session: Session,
    principal: Principal,
    body: SpaceCreate,
    defaults: dict[str, object],
    endpoints: EndpointPolicy,
) -> Space:
    """A new space; ``defaults`` (the service's reflection and embedder) fill what the body
    leaves out."""
    require(principal, Permission.SPACE_ADMIN)
    if not principal.may_touch(body.name):
        raise Forbidden(f"this key is not scoped to space {body.name!r}")
    repository = SpaceRepository(session)
    if repository.by_name(body.name) is not None:
        raise Conflict(f"space {body.name!r} exists")
    config = _validated({**defaults, **body.config.model_dump(exclude_none=True)})
    _check_endpoint(config, endpoints)
    return repository.add(
        Space(
            name=body.name,
            task=body.task.model_dump(mode="json"),
            config=config.model_dump(mode="json"),
            episodes_ended=0,
            last_consolidated_episode=0,
            pending_surprises=0,
            version=1,
        )
    )


def page(session: Session, principal: Principal, cursor: str | None, limit: int) -> Page[SpaceRead]:
    require(principal, Permission.SPACE_READ)
    after = str_cursor(cursor)
    rows = SpaceRepository(session).page(principal.spaces, after, limit + 1)
    more = len(rows) > limit
    rows = rows[:limit]
    return Page[SpaceRead](
        items=[read(s) for s in rows],
        next_cursor=encode_cursor(rows[-1].name) if more else None,
    )


def get(session: Session, principal: Principal, name: str) -> Space:
    return space_for(session, principal, name, Permission.SPACE_READ)


def _validated(config: dict[str, object]) -> SpaceConfig:
    """The merged config, or a 422 naming what is wrong with it (checks across fields)."""
    try:
        return SpaceConfig.model_validate(config)
    except ValidationError as error:
        problems = "; ".join(e["msg"] for e in error.errors())
        raise Invalid(f"config: {problems}") from error


def _check_endpoint(config: SpaceConfig, endpoints: EndpointPolicy) -> None:
    """422 unless the service allows the model endpoint and key variable the config names."""
    if config.openai is None:
        return
    problem = endpoints.url_problem(str(config.openai.base_url))
    if problem is not None:
        raise Invalid(f"config.openai.base_url: {problem}")
    name = config.openai.api_key_env
    problem = None if name is None else endpoints.key_problem(name)
    if problem is not None:
        raise Invalid(f"config.openai.api_key_env: {problem}")


def update(
    session: Session,
    principal: Principal,
    name: str,
    body: SpaceUpdate,
    if_match: str | None,
    endpoints: EndpointPolicy,
) -> Space:
    space = space_for(session, principal, name, Permission.SPACE_CONFIGURE, lock=True)
    check_if_match(if_match, etag(space))
    if body.task is not None:
        space.task = body.task.model_dump(mode="json")
    if body.config is not None:
        # A setting given as null goes back to its default.
        patch = body.config.model_dump(mode="json", exclude_unset=True)
        kept = {k: v for k, v in {**space.config, **patch}.items() if v is not None}
        merged = _validated(kept)
        # A config stored before the allow-list changed is judged when its backend is touched.
        if "openai" in patch or "reflection" in patch:
            _check_endpoint(merged, endpoints)
        space.config = merged.model_dump(mode="json")
    space.version += 1
    SpaceRepository(session).configured(space.id)
    session.flush()
    return space


def delete(session: Session, principal: Principal, name: str) -> int:
    """Delete a space and everything in it; answers its id, whose keyframe folder the caller
    removes once this commits."""
    space = space_for(session, principal, name, Permission.SPACE_ADMIN)
    SpaceRepository(session).delete(space)
    return space.id
