"""Consequence links for a request's experiences: read what the episodes already hold, let the
loop resolve the links and eventual outcomes, and write both with the new experiences."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

from sqlalchemy.orm import Session

from service.errors import Invalid
from service.loop.hindsight import Arriving, Before, Cause, LinkError, names, resolve, touched
from service.loop.rules import Observed, RuleView, consistent
from service.models import Experience
from service.repositories.consequences import ConsequenceRepository, EpisodeRow
from service.schemas.experience import ExperienceCreate
from service.schemas.space import SpaceConfig


@dataclass
class LinkPlan:
    """What a request will write besides its experiences."""

    eventual: dict[int, bool] = field(default_factory=dict)  # request index -> outcome
    causes: dict[int, list[Cause]] = field(default_factory=dict)
    undone: dict[int, list[Cause]] = field(default_factory=dict)
    inferred: set[int] = field(default_factory=set)
    turned: list[EpisodeRow] = field(default_factory=list)

    def outcome(self, index: int, success: bool) -> bool:
        return self.eventual.get(index, success)


def needed(items: Sequence[ExperienceCreate], config: SpaceConfig) -> bool:
    """Whether a request has links to resolve at all (most have none: no query is made)."""
    if any(item.caused_by or item.undoes for item in items):
        return True
    return config.hindsight is not None and any(not item.outcome.success for item in items)


def plan(
    session: Session,
    space_id: int,
    config: SpaceConfig,
    items: Sequence[ExperienceCreate],
    fresh: Sequence[int],
) -> LinkPlan:
    """Resolve the links of the request's new experiences (``fresh``: their indexes); a
    422 names the first ``caused_by`` that is not an earlier experience of its episode."""
    if not fresh or not needed([items[i] for i in fresh], config):
        return LinkPlan()
    repository = ConsequenceRepository(session)
    rows = repository.episode_rows(space_id, {items[i].episode for i in fresh})
    hindsight = config.hindsight
    object_key = hindsight.object_key if hindsight else ""
    before = [
        Before(
            id=row.id,
            client_id=row.client_id,
            episode=row.episode,
            success=row.success,
            eventual_success=row.eventual_success,
            touches=touched(row.state, row.action_args, object_key) if hindsight else frozenset(),
        )
        for row in rows
    ]
    arriving = [_arriving(i, items[i], config) for i in fresh]
    prefix = "experiences[{}]." if len(items) > 1 else ""
    try:
        resolved = resolve(arriving, before, repository.causes_of([r.id for r in rows]), True)
    except LinkError as error:
        raise Invalid(prefix.format(error.index) + str(error)) from None
    turned = set(resolved.turned)
    return LinkPlan(
        eventual=resolved.eventual,
        causes=resolved.causes,
        undone=resolved.undone,
        inferred=resolved.inferred,
        turned=[row for row in rows if row.id in turned],
    )


def _arriving(index: int, item: ExperienceCreate, config: SpaceConfig) -> Arriving:
    hindsight = config.hindsight
    blames: frozenset[str] = frozenset()
    touches: frozenset[str] = frozenset()
    if hindsight is not None:
        blames = names(item.symbolic_state.get(hindsight.blame_key))
        touches = touched(item.symbolic_state, item.action.args, hindsight.object_key)
    return Arriving(
        index=index,
        client_id=item.client_id,
        episode=item.episode,
        success=item.outcome.success,
        caused_by=tuple(item.caused_by),
        undoes=tuple(item.undoes),
        blames=blames,
        touches=touches,
    )


def turned_values(
    turned: Sequence[EpisodeRow], views: Mapping[str, RuleView], resonance_on: bool
) -> tuple[list[dict[str, Any]], int]:
    """New ``rho`` and ``surprise`` for stored experiences that turned out failures, judged
    against the rules that were active for them; and how many became surprises."""
    changes: list[dict[str, Any]] = []
    surprised = 0
    for row in turned:
        active = [views[r] for r in row.active_rules if r in views]
        observed = Observed(row.action_type, row.state, False)
        agreed = sum(1 for rule in active if consistent(rule, observed))
        rho = agreed / len(active) if active else 0.0
        surprise = rho < 1.0 or not resonance_on
        surprised += surprise and not row.surprise
        changes.append({"id": row.id, "rho": rho, "surprise": surprise or row.surprise})
    return changes, surprised


def write(
    session: Session,
    space_id: int,
    plan: LinkPlan,
    rows: Mapping[int, Experience],
    changes: Sequence[dict[str, Any]],
) -> None:
    """Store the links (``rows``: the request's new experiences by index, flushed) and the
    stored experiences the request turned into failures."""
    repository = ConsequenceRepository(session)
    links: list[dict[str, Any]] = []
    for undoes, found in ((False, plan.causes), (True, plan.undone)):
        for index, causes in found.items():
            effect = rows[index].id
            for kind, key in causes:
                cause = rows[key].id if kind == "new" else key
                links.append(
                    {
                        "space_id": space_id,
                        "cause_id": cause,
                        "effect_id": effect,
                        "inferred": not undoes and index in plan.inferred,
                        "undoes": undoes,
                    }
                )
    repository.add_all(links)
    repository.turned_out(changes)
