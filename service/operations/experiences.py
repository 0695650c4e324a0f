"""Read experiences back, with their consequence links, and their stored keyframes."""

from __future__ import annotations

from collections.abc import Sequence

from sqlalchemy.orm import Session

from service.auth import Permission, Principal
from service.errors import NotFound
from service.models import Consequence, Experience
from service.operations.common import encode_cursor, int_cursor, space_for
from service.repositories.consequences import ConsequenceRepository
from service.repositories.experiences import ExperienceFilter, ExperienceRepository
from service.schemas.common import Page
from service.schemas.experience import ExperienceRead
from service.storage.keyframes import KeyframeStore


def read(
    row: Experience,
    caused_by: Sequence[int] = (),
    consequences: Sequence[int] = (),
    undoes: Sequence[int] = (),
) -> ExperienceRead:
    return ExperienceRead(
        id=row.id,
        client_id=row.client_id,
        episode=row.episode,
        step=row.step,
        action=row.action,
        outcome=row.outcome,
        context=row.context,
        symbolic_state=row.symbolic_state,
        observation=row.observation,
        applied_principles=list(row.applied.get("principles", [])),
        applied_hypotheses=list(row.applied.get("hypotheses", [])),
        caused_by=sorted(caused_by),
        undoes=sorted(undoes),
        consequences=sorted(consequences),
        eventual_success=row.eventual_success,
        probe_of=row.probe_of,
        rho=row.rho,
        surprise=row.surprise,
        folded=row.folded,
        folded_into=row.folded_into,
        created_at=row.created_at,
    )


def page(
    session: Session,
    principal: Principal,
    space_name: str,
    where: ExperienceFilter,
    cursor: str | None,
    limit: int,
) -> Page[ExperienceRead]:
    space = space_for(session, principal, space_name, Permission.EXPERIENCE_READ)
    rows = ExperienceRepository(session).page(space.id, where, int_cursor(cursor), limit + 1)
    more = len(rows) > limit
    rows = list(rows[:limit])
    links = ConsequenceRepository(session)
    ids = [r.id for r in rows]
    causes: dict[int, list[int]] = {}
    undone: dict[int, list[int]] = {}
    effects: dict[int, list[int]] = {}
    for effect, cause, undoes in links.links_of(Consequence.effect_id, ids):
        (undone if undoes else causes).setdefault(effect, []).append(cause)
    for effect, cause, _ in links.links_of(Consequence.cause_id, ids):
        effects.setdefault(cause, []).append(effect)
    return Page[ExperienceRead](
        items=[
            read(r, causes.get(r.id, ()), effects.get(r.id, ()), undone.get(r.id, ())) for r in rows
        ],
        next_cursor=encode_cursor(rows[-1].id) if more else None,
    )


def keyframe(
    session: Session, principal: Principal, space_name: str, name: str, store: KeyframeStore
) -> tuple[str, bytes]:
    """A stored keyframe image of the space, by the file name its experience gives."""
    space = space_for(session, principal, space_name, Permission.EXPERIENCE_READ)
    loaded = store.load(f"{space.id}/{name}")
    if loaded is None:
        raise NotFound(f"no keyframe {name!r} in space {space_name!r}")
    return loaded
