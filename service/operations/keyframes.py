"""Keyframe files and the experiences that refer to them.

A file is shared by every experience of its space that carried the same image, so it may only
go when none refers to it any more. Two rules make that safe next to writers recording the
same image at the same moment:

- a writer counts its references in the transaction that stores its experiences, and once
  it holds their rows puts back any file that is missing (a sweep may have removed it between
  the writer's read and its write);
- a file is removed only by a transaction that deletes its row while nothing refers to it,
  before that transaction commits; a writer wanting the file waits for that row, finds it
  gone, and puts the file back.
"""

from __future__ import annotations

import logging
from collections import Counter
from collections.abc import Iterable, Mapping, Sequence
from typing import Any

from sqlalchemy.exc import SQLAlchemyError
from sqlalchemy.orm import Session

from service.db.session import Database
from service.models import Experience
from service.repositories.keyframes import KeyframeRepository
from service.repositories.spaces import SpaceRepository
from service.storage.keyframes import Checked, KeyframeStore, name_of

log = logging.getLogger("physmem.keyframes")

Frames = Sequence[Sequence[Checked | None]]


def names_in(observations: Iterable[Mapping[str, Any]]) -> Counter[str]:
    """How often each stored keyframe file is referred to by these observations."""
    names: Counter[str] = Counter()
    for observation in observations:
        for frame in observation.get("keyframes") or ():
            ref = frame.get("ref") if isinstance(frame, Mapping) else None
            name = name_of(ref) if isinstance(ref, str) else None
            if name is not None:
                names[name] += 1
    return names


def _checked(frames: Frames) -> list[Checked]:
    return [c for per_item in frames for c in per_item if c is not None]


def hold(
    session: Session,
    store: KeyframeStore,
    space_id: int,
    rows: Sequence[Experience],
    frames: Frames,
) -> None:
    """In the write transaction of new experiences: count their references, then make sure
    each file is there."""
    names = names_in(r.observation for r in rows)
    if not names:
        return
    KeyframeRepository(session).hold(space_id, names)
    for checked in _checked(frames):
        store.save(space_id, checked)


def release(session: Session, space_id: int, observations: Iterable[Mapping[str, Any]]) -> None:
    """In the transaction that deletes experiences: their references go with them."""
    KeyframeRepository(session).release(space_id, names_in(observations))


def release_unreferenced(database: Database, store: KeyframeStore) -> int:
    """Remove every file nothing refers to; answers how many went."""
    removed = 0
    while True:
        with database.unit_of_work() as session:
            taken = KeyframeRepository(session).take_unreferenced()
            for space_id, name in taken:
                store.remove(space_id, name)
        removed += len(taken)
        if not taken:
            return removed


def abandon(database: Database, store: KeyframeStore, space_name: str, frames: Frames) -> None:
    """A request failed after saving its files: the ones nobody else refers to go now.
    Best effort; what is left (the database may be down) the sweep finds later."""
    names = {c.file_name for c in _checked(frames)}
    if not names:
        return
    try:
        with database.unit_of_work() as session:
            space = SpaceRepository(session).head(space_name)
            if space is None:
                return
            repository = KeyframeRepository(session)
            repository.adopt(space.id, names)
            for space_id, name in repository.take_unreferenced(space.id, names):
                store.remove(space_id, name)
    except SQLAlchemyError as error:
        log.warning("keyframes of a failed write are left for the sweep: %s", error)
