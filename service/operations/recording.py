"""Record experiences: replays, consequence links, resonance, then one short write."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

from sqlalchemy import update
from sqlalchemy.exc import IntegrityError
from sqlalchemy.orm import Session

from service.auth import Permission, Principal
from service.db.base import utcnow
from service.db.session import Database
from service.errors import Conflict, Invalid
from service.loop.forgetting import carried
from service.loop.resonance import Agreement, resonance, verdicts
from service.loop.rules import Observed, RuleView
from service.models import Experience, Rule
from service.operations import consequences, demotion, keyframes
from service.operations.common import (
    allowed,
    config_of,
    content_hash,
    head_for,
)
from service.operations.rules import view
from service.operations.served import ServedCache, Snapshot
from service.repositories.experiences import ExperienceRepository
from service.repositories.rules import RuleRepository
from service.repositories.spaces import SpaceHead, SpaceRepository
from service.schemas.experience import ExperienceCreate, RecordResult
from service.schemas.space import SpaceConfig
from service.storage.keyframes import Checked, KeyframeStore

ATTEMPTS = 3


def result(row: Experience, demoted: Sequence[str] = ()) -> RecordResult:
    return RecordResult(
        id=row.id,
        client_id=row.client_id,
        rho=row.rho,
        surprise=row.surprise,
        active_rules=list(row.active_rules),
        demoted=list(demoted),
    )


@dataclass
class _Rules:
    """The rules an incoming experience can be checked against, fetched once per request."""

    snapshot: Snapshot
    by_id: dict[str, RuleView]

    @classmethod
    def load(
        cls, session: Session, space: SpaceHead, wanted: set[str], cache: ServedCache
    ) -> _Rules:
        snapshot = cache.get(session, space)
        # Only the rules the request names: a dict of every served rule costs O(rules).
        served = snapshot.by_id
        by_id = {rid: served[rid].view for rid in wanted if rid in served}
        missing = wanted - by_id.keys()
        if missing:
            by_id.update({r.id: view(r) for r in RuleRepository(session).by_ids(space.id, missing)})
        return cls(snapshot, by_id)

    def candidates(self, action: str, state: dict[str, Any]) -> list[RuleView]:
        """The served rules that can predict this action in this state (a superset)."""
        return [r.view for r in self.snapshot.candidates(action, state)]


@dataclass(frozen=True, slots=True)
class Recorded:
    results: list[RecordResult]
    created: int


Frames = list[list[Checked | None]]


def check_keyframes(
    store: KeyframeStore,
    items: Sequence[ExperienceCreate],
    principal: Principal,
    space_name: str,
) -> Frames:
    """Decode every inline keyframe of a request before anything is written: one bad image
    and the whole request is a 422 with nothing stored. ``None`` marks a URI keyframe.
    A key that may not write to the space gets its 403 before any image is opened."""
    allowed(principal, space_name, Permission.EXPERIENCE_WRITE)
    checked: Frames = []
    for index, item in enumerate(items):
        frames = item.observation.keyframes
        where = (
            "experiences[{}].observation.keyframes[{}]"
            if len(items) > 1
            else ("observation.keyframes[{1}]")
        )
        checked.append(
            [
                store.check(f.model_dump(), where.format(index, n)) if f.data is not None else None
                for n, f in enumerate(frames)
            ]
        )
    return checked


def _observation(
    item: ExperienceCreate, frames: list[Checked | None], store: KeyframeStore, space: SpaceHead
) -> dict[str, Any]:
    observation = item.observation.model_dump(mode="json", exclude={"keyframes"})
    if not item.observation.keyframes:
        return observation
    kept: list[dict[str, Any]] = []
    for frame, checked in zip(item.observation.keyframes, frames, strict=True):
        if checked is None:
            kept.append({"role": frame.role, "uri": frame.uri, "media_type": frame.media_type})
            continue
        ref = store.save(space.id, checked)
        kept.append(
            {
                "role": checked.role,
                "ref": ref,
                "uri": f"/v1/spaces/{space.name}/keyframes/{ref.split('/', 1)[1]}",
                "media_type": checked.media_type,
                "sha256": checked.sha256,
                "bytes": len(checked.data),
                "width": checked.width,
                "height": checked.height,
            }
        )
    observation["keyframes"] = kept
    return observation


@dataclass
class _Prepared:
    """A request's experiences, decided in a read transaction and not yet written."""

    space: SpaceHead
    config: SpaceConfig
    rows: list[Experience]  # the new ones, in order
    # Per item: its answer if it replays a stored experience, else the new row it became.
    answer: list[RecordResult | Experience]
    resonance: bool
    gamma: float
    links: consequences.LinkPlan
    by_index: dict[int, Experience]  # the new rows by their place in the request
    turned: list[dict[str, Any]]  # stored experiences that turned out failures
    surprised: int  # how many of those became surprises
    tested: list[list[Agreement]]  # each new row's verdicts on the served principles


def record(
    database: Database,
    principal: Principal,
    space_name: str,
    items: Sequence[ExperienceCreate],
    max_batch: int,
    cache: ServedCache,
    store: KeyframeStore,
    frames: Frames | None = None,
) -> Recorded:
    """Decide in a read transaction, then write in a short one.

    Everything that takes time (the space, the retries among the batch, consequence links,
    resonance against the served rules, keyframe files) happens before the write lock is
    taken; the write transaction only inserts the rows and counts surprises and
    reinforcements. A concurrent writer that stored one of these client_ids first makes the
    insert fail; the next pass then finds it and answers it as a replay.
    """
    if len(items) > max_batch:
        raise Invalid(f"experiences: at most {max_batch} in one batch, got {len(items)}")
    checked = check_keyframes(store, items, principal, space_name) if frames is None else frames
    try:
        for attempt in range(ATTEMPTS):
            with database.unit_of_work(write=False) as session:
                prepared = _prepare(session, principal, space_name, items, cache, store, checked)
            if not prepared.rows:
                return Recorded([_answered(a, {}) for a in prepared.answer], 0)
            try:
                with database.unit_of_work(write=True) as session:
                    demoted = _write(session, prepared)
                    keyframes.hold(session, store, prepared.space.id, prepared.rows, checked)
            except IntegrityError:
                if attempt == ATTEMPTS - 1:
                    raise
                continue
            by_row = {id(prepared.rows[row]): ids for row, ids in demoted.items()}
            return Recorded([_answered(a, by_row) for a in prepared.answer], len(prepared.rows))
    except BaseException:
        # Files saved for rows that were never committed go, unless something else uses them.
        keyframes.abandon(database, store, space_name, checked)
        raise
    raise AssertionError("unreachable")


def _answered(answer: RecordResult | Experience, demoted: dict[int, list[str]]) -> RecordResult:
    """The answer for an item: a replay's as first given (without what its first write
    demoted), a new row's with the principles it demoted."""
    if isinstance(answer, RecordResult):
        return answer
    return result(answer, demoted.get(id(answer), ()))


def _fresh(
    items: Sequence[ExperienceCreate],
    hashes: Sequence[str],
    stored: dict[str, tuple[str, RecordResult | Experience]],
) -> list[int]:
    """The indexes of the items that are new: not a retry of a stored experience, nor of an
    earlier item of the same request (409 when a client_id comes back with another body)."""
    fresh: list[int] = []
    first: dict[str, str] = {}
    for index, (item, body_hash) in enumerate(zip(items, hashes, strict=True)):
        client_id = item.client_id
        earlier = stored.get(client_id) if client_id else None
        known = earlier[0] if earlier is not None else first.get(client_id or "")
        if client_id and known is not None:
            if known != body_hash:
                raise Conflict(
                    f"experiences[{index}]: client_id {client_id!r} was first "
                    "recorded with a different body"
                )
            continue
        if client_id:
            first[client_id] = body_hash
        fresh.append(index)
    return fresh


def _probes_known(
    session: Session, space: SpaceHead, items: Sequence[ExperienceCreate], fresh: Sequence[int]
) -> None:
    wanted = {items[i].probe_of for i in fresh if items[i].probe_of}
    if not wanted:
        return
    found = {r.id for r in RuleRepository(session).by_ids(space.id, {w for w in wanted if w})}
    for index in fresh:
        probe = items[index].probe_of
        if probe and probe not in found:
            where = f"experiences[{index}]." if len(items) > 1 else ""
            raise Invalid(f"{where}probe_of: no rule {probe!r} in space {space.name!r}")


def _prepare(
    session: Session,
    principal: Principal,
    space_name: str,
    items: Sequence[ExperienceCreate],
    cache: ServedCache,
    store: KeyframeStore,
    frames: Frames,
) -> _Prepared:
    space = head_for(session, principal, space_name, Permission.EXPERIENCE_WRITE)
    config = config_of(space)
    hashes = [content_hash(item) for item in items]
    stored = ExperienceRepository(session).by_client_ids(
        space.id, {i.client_id for i in items if i.client_id}
    )
    # client_id -> (the body's hash, what to answer for it)
    known: dict[str, tuple[str, RecordResult | Experience]] = {
        client_id: (row.body_hash, result(row)) for client_id, row in stored.items()
    }
    fresh = _fresh(items, hashes, known)
    _probes_known(session, space, items, fresh)
    links = consequences.plan(session, space.id, config, items, fresh)
    wanted = {rid for i in items for rid in (*i.applied_principles, *i.applied_hypotheses)}
    wanted |= {rid for row in links.turned for rid in row.active_rules}
    rules = _Rules.load(session, space, wanted, cache) if fresh else None
    fresh_set = set(fresh)
    rows: list[Experience] = []
    by_index: dict[int, Experience] = {}
    first_row: dict[str, Experience] = {}
    answer: list[RecordResult | Experience] = []
    tested: list[list[Agreement]] = []  # each new row's verdicts on the served principles
    for index, (item, body_hash) in enumerate(zip(items, hashes, strict=True)):
        if index not in fresh_set:
            client_id = item.client_id or ""
            answer.append(known[client_id][1] if client_id in known else first_row[client_id])
            continue
        assert rules is not None
        eventual = links.outcome(index, item.outcome.success)
        observed = Observed(item.action.type, item.symbolic_state, eventual)
        applied_ids = [*item.applied_principles, *item.applied_hypotheses]
        applied = [rules.by_id[i] for i in applied_ids if i in rules.by_id] if applied_ids else None
        pool = rules.candidates(item.action.type, item.symbolic_state)
        if applied is None:
            spoken = verdicts(observed, pool)
            echo = resonance(spoken)
            tested.append([(rule, ok) for rule, ok in spoken if rule.tier == "principle"])
        else:
            echo = resonance(verdicts(observed, applied))
            # A principle the client did not apply can still be contradicted.
            tested.append(verdicts(observed, (r for r in pool if r.tier == "principle")))
        row = Experience(
            space_id=space.id,
            client_id=item.client_id,
            body_hash=body_hash,
            episode=item.episode,
            step=item.step,
            recorded_episode=space.episodes_ended,
            action_type=item.action.type,
            action=item.action.model_dump(mode="json"),
            success=item.outcome.success,
            eventual_success=eventual,
            reward=item.outcome.reward,
            fail_tag=item.outcome.fail_tag,
            error_code=item.outcome.error_code,
            outcome=item.outcome.model_dump(mode="json"),
            context=item.context,
            symbolic_state=item.symbolic_state,
            observation=_observation(item, frames[index], store, space),
            applied={"principles": item.applied_principles, "hypotheses": item.applied_hypotheses},
            active_rules=list(echo.active),
            rho=echo.rho,
            # Without the resonance filter every experience is news to consolidation.
            surprise=echo.surprise or not config.resonance,
            folded=False,
            probe_of=item.probe_of,
        )
        rows.append(row)
        by_index[index] = row
        answer.append(row)
        if item.client_id:
            first_row[item.client_id] = row
    turned, surprised = consequences.turned_values(
        links.turned, rules.by_id if rules else {}, config.resonance
    )
    gamma = config.decay_gamma if config.forgetting else 1.0
    return _Prepared(
        space,
        config,
        rows,
        answer,
        config.resonance,
        gamma,
        links,
        by_index,
        turned,
        surprised,
        tested,
    )


def _write(session: Session, prepared: _Prepared) -> dict[int, list[str]]:
    """Insert the rows and what follows from them; the principles demoted, by row."""
    space = prepared.space
    spaces = SpaceRepository(session)
    # Experiences of one space get their ids under its row lock, so ids follow commit order
    # and a cycle's watermark (the largest id it read) never skips a late commit.
    spaces.lock(space.id)
    demoted = demotion.demote(session, space, prepared.config, prepared.tested)
    ExperienceRepository(session).add_all(prepared.rows)
    consequences.write(session, space.id, prepared.links, prepared.by_index, prepared.turned)
    surprises = sum(1 for r in prepared.rows if r.surprise) + prepared.surprised
    if surprises:
        spaces.note_surprises(space.id, surprises, utcnow())
    if prepared.resonance:
        _reinforce(session, space, prepared.rows, prepared.gamma)
    return demoted


def _reinforce(
    session: Session, space: SpaceHead, rows: Sequence[Experience], gamma: float
) -> None:
    """rho == 1: every active rule anticipated the outcome; its principles count as reinforced
    in the episode under way, which stops their decay for that episode."""
    reinforced = {rid for r in rows if r.rho == 1.0 for rid in r.active_rules}
    if not reinforced:
        return
    clock = space.episodes_ended
    rules = RuleRepository(session)
    state = rules.reinforcement_state(space.id, reinforced)
    first = [
        {
            "id": rid,
            "importance": carried(importance, since, clock, gamma, pinned),
            "reinforced_episode": clock + 1,
        }
        for rid, importance, since, pinned in state
        if since < clock + 1
    ]
    if first:
        # No rules revision bump: served snapshots catch up on importance by the clock
        # (service.operations.served.VITALS_EPISODES).
        session.execute(update(Rule), first, execution_options={"synchronize_session": False})
    # The ids are this space's principles (``reinforcement_state``): by primary key alone, as
    # with the space in the WHERE clause SQLite walks every rule of the space.
    session.execute(
        update(Rule)
        .where(Rule.id.in_([rid for rid, *_ in state]))
        .values(reinforcements=Rule.reinforcements + 1)
        .execution_options(synchronize_session=False)
    )
