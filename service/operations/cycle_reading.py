"""What a consolidation cycle reads, in one transaction: the served rules, the experiences to
attribute and to cluster, and the state vectors already computed, as plain data."""

from __future__ import annotations

import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray
from sqlalchemy.orm import Session

from service.embedding import Embedder, embedder_for
from service.loop.cycle import Held, Stored
from service.loop.rules import state_text
from service.models import Rule, Space
from service.operations.common import config_of
from service.operations.rules import record_of, view
from service.reflection.base import Case, Known
from service.repositories.experiences import CycleRow, ExperienceRepository
from service.repositories.rules import RuleRepository
from service.schemas.space import SpaceConfig

READ_LIMIT = 20_000
# Folded experiences read for the drafter to check conditions within refuted ones against.
FOLDED_LIMIT = 5_000


def _case(row: CycleRow) -> Case:
    frames = row.observation.get("keyframes") if isinstance(row.observation, dict) else None
    refs = tuple(
        str(f["ref"]) for f in frames or () if isinstance(f, dict) and isinstance(f.get("ref"), str)
    )
    return Case(
        id=row.id,
        action_type=row.action_type,
        state=row.symbolic_state,
        success=row.eventual_success,
        fail_tag=row.fail_tag,
        text=str(row.action.get("text", "")),
        keyframes=refs,
    )


def _held(rule: Rule) -> Held:
    return Held(
        view=view(rule),
        record=record_of(rule),
        attributed_through=rule.attributed_through,
        pinned=rule.pinned,
        created_episode=rule.created_episode,
        attributed_from=rule.attributed_from,
    )


def state_key(state: dict[str, Any]) -> str:
    return state_text(state)


@dataclass
class Snapshot:
    """Everything a cycle decides on, as plain data: no session is open while it thinks."""

    space_id: int
    name: str
    episode: int
    surprises: int
    fresh_after: int
    newest: int
    config: SpaceConfig
    task: dict[str, Any]
    held: list[Held]
    versions: dict[str, int]
    stored: list[Stored]
    folded: set[int]
    vectors: dict[str, bytes]
    fingerprints: frozenset[str]
    refuted: frozenset[str]
    statements: list[str]
    known: list[Known]
    rejudged: list[int]
    read_ms: float
    # Folded earlier, of the actions refuted rules speak of: what refuted them may be there.
    aside: list[Case] = field(default_factory=list)


def read(session: Session, space: Space) -> Snapshot:
    started = time.perf_counter()
    config = config_of(space)
    rules = RuleRepository(session)
    # What a cycle attributes is what is served: hypotheses under test, active principles.
    held_rules = list(rules.served(space.id))
    oldest = min((r.attributed_through for r in held_rules), default=space.consolidated_through)
    experiences = ExperienceRepository(session)
    rows = experiences.for_cycle(space.id, oldest, READ_LIMIT)
    refuted_prints, refuted_actions = rules.refuted(space.id)
    # Folded rows newer than ``oldest`` are among ``rows`` already.
    read_ids = {row.id for row in rows}
    aside = [
        _case(row)
        for row in experiences.folded_for(space.id, refuted_actions, oldest, FOLDED_LIMIT)
        if row.id not in read_ids
    ]
    aside += [_case(row) for row in rows if row.folded and row.action_type in refuted_actions]
    vectors: dict[str, bytes] = {}
    if embedder_for(config.embedder).stored:
        for row in rows:
            if row.embedding is not None:
                vectors.setdefault(state_key(row.symbolic_state), row.embedding)
    return Snapshot(
        space_id=space.id,
        name=space.name,
        episode=space.episodes_ended,
        surprises=space.pending_surprises,
        fresh_after=space.consolidated_through,
        newest=max((r.id for r in rows), default=space.consolidated_through),
        config=config,
        task=dict(space.task),
        held=[_held(r) for r in held_rules],
        versions={r.id: r.version for r in held_rules},
        stored=[Stored(_case(r), r.surprise, r.rejudge, r.recorded_episode) for r in rows],
        folded={r.id for r in rows if r.folded},
        vectors=vectors,
        fingerprints=frozenset(rules.fingerprints(space.id)),
        refuted=frozenset(refuted_prints),
        statements=list(rules.statements(space.id)),
        known=[Known(tuple(r.actions), r.when, r.expect) for r in held_rules],
        rejudged=[r.id for r in rows if r.rejudge],
        read_ms=(time.perf_counter() - started) * 1000,
        aside=aside,
    )


def centred(vectors: NDArray[np.float32]) -> NDArray[np.float32]:
    """Vectors minus their mean, renormalised. A sentence model gives every state of one task
    a large shared component (cosine 0.7 to 0.95 between any two), which would put them all
    in one cluster; without it the differences decide."""
    if len(vectors) < 2:
        return vectors
    shifted = vectors - vectors.mean(axis=0, keepdims=True)
    norms = np.linalg.norm(shifted, axis=1, keepdims=True)
    return np.asarray(shifted / np.where(norms == 0, 1.0, norms), dtype=np.float32)


def embedding(
    embedder: Embedder, known: dict[str, bytes], fresh: dict[int, bytes]
) -> Callable[[Sequence[Case]], NDArray[np.float32]]:
    """State vectors, reusing the ones stored with earlier experiences of the same state;
    new ones are collected in ``fresh`` (by experience id) for the write phase to keep."""

    def embed(cases: Sequence[Case]) -> NDArray[np.float32]:
        if not embedder.stored:
            return embedder.states([c.state for c in cases])
        out = np.zeros((len(cases), embedder.dimensions), dtype=np.float32)
        missing: list[int] = []
        for index, case in enumerate(cases):
            raw = known.get(state_key(dict(case.state)))
            if raw is not None and len(raw) == 4 * embedder.dimensions:
                out[index] = np.frombuffer(raw, dtype=np.float32)
            else:
                missing.append(index)
        if missing:
            computed = embedder.states([cases[i].state for i in missing])
            for vector, index in zip(computed, missing, strict=True):
                out[index] = vector
                fresh[cases[index].id] = vector.astype(np.float32).tobytes()
        return centred(out) if embedder.centre else out

    return embed
