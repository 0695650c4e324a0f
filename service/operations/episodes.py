"""Episode end: the clock ticks, unreinforced principles decay, episodic memory is collected."""

from __future__ import annotations

from sqlalchemy.orm import Session

from service.auth import Permission, Principal
from service.db.base import utcnow
from service.loop.forgetting import DecayInput, importance_at, retirements
from service.models import Episode, Space
from service.operations import keyframes
from service.operations.common import config_of, space_for
from service.operations.rules import record_change, snapshot
from service.repositories.episodes import EpisodeRepository
from service.repositories.experiences import ExperienceRepository
from service.repositories.rules import RuleRepository
from service.repositories.spaces import SpaceRepository
from service.schemas.episode import EpisodeEnd, EpisodeEndResult


def end(
    session: Session, principal: Principal, space_name: str, label: str, body: EpisodeEnd
) -> tuple[EpisodeEndResult, bool]:
    """End an episode once; ending it again answers what the first end did."""
    space = space_for(session, principal, space_name, Permission.EPISODE_END)
    episodes = EpisodeRepository(session)
    known = episodes.by_label(space.id, label)
    if known is not None:
        return EpisodeEndResult.model_validate(known.result), False
    config = config_of(space)
    number = SpaceRepository(session).advance_clock(space.id)
    count, mean_rho = ExperienceRepository(session).episode_summary(space.id, label)
    decayed = retired = collected = 0
    if config.forgetting:
        decayed, retired = _decay(
            session, space, number, config.decay_gamma, config.retire_importance
        )
        collected = collect_episodic(
            session, space, number, config.n_max, config.folded_ttl_episodes
        )
    outcome = EpisodeEndResult(
        episode=label,
        number=number,
        experiences=count,
        mean_rho=mean_rho,
        decayed=decayed,
        retired=retired,
        collected=collected,
        consolidation_due=number - space.last_consolidated_episode
        >= config.consolidation_interval_episodes,
    )
    episodes.add(
        Episode(
            space_id=space.id,
            label=label,
            number=number,
            success=body.success,
            score=body.score,
            experiences=count,
            mean_rho=mean_rho,
            result=outcome.model_dump(mode="json"),
        )
    )
    return outcome, True


def _decay(
    session: Session, space: Space, number: int, gamma: float, floor: float
) -> tuple[int, int]:
    """Decay is lazy (see loop.forgetting.importance_at): ending an episode writes nothing but
    the retirement of principles that fell under the floor. Returns (decayed, retired)."""
    rules = RuleRepository(session)
    inputs = [DecayInput(*row) for row in rules.decay_inputs(space.id)]
    decayed = sum(1 for p in inputs if not p.pinned and p.reinforced_episode < number)
    retiring = retirements(inputs, number, gamma, floor)
    now = utcnow()
    for rule in rules.by_ids(space.id, retiring):
        before = snapshot(rule)
        rule.importance = importance_at(rule.importance, rule.reinforced_episode, number, gamma)
        rule.reinforced_episode = number
        rule.status = "retired"
        rule.version += 1
        rule.updated_at = now
        session.flush()
        record_change(session, rule, "retire", None, before, now)
    return decayed, len(retiring)


# Experiences deleted per statement (and whose keyframe references are read per statement).
COLLECT_BATCH = 500


def collect_episodic(session: Session, space: Space, number: int, n_max: int, ttl: int) -> int:
    """Over ``n_max``, what ``loop.forgetting.collect`` picks, chosen in SQL: every folded
    experience older than the TTL, then while still over, the oldest by priority (folded,
    failures, successes). Only the ids of those that go are read."""
    experiences = ExperienceRepository(session)
    total, _ = experiences.counts(space.id)
    if total <= n_max:
        return 0
    recorded_before = number - ttl  # older than the TTL: number - recorded_episode > ttl
    doomed = experiences.expired_folded(space.id, recorded_before)
    excess = total - len(doomed) - n_max
    if excess > 0:
        doomed += experiences.first_to_collect(space.id, recorded_before, excess)
    collected = 0
    for start in range(0, len(doomed), COLLECT_BATCH):
        batch = doomed[start : start + COLLECT_BATCH]
        keyframes.release(session, space.id, experiences.observations(batch))
        collected += experiences.delete_ids(batch)
    return collected
