"""`keyframes.sweep`: remove keyframe files that no experience refers to.

Files counted as unreferenced (collected or deleted experiences) go at once; files no row
counts at all (a write that failed after saving them, or a crash in between) go once they
have been left alone for ``orphan_seconds``, longer than any write takes; the folders of
deleted spaces go whole.
"""

from __future__ import annotations

import logging
from dataclasses import dataclass

from service.db.session import Database
from service.operations.keyframes import release_unreferenced
from service.repositories.keyframes import KeyframeRepository
from service.repositories.spaces import SpaceRepository
from service.storage.keyframes import KeyframeStore

log = logging.getLogger("physmem.jobs")

ORPHAN_SECONDS = 3600.0


@dataclass(frozen=True, slots=True)
class Swept:
    spaces: int  # folders of deleted spaces removed
    adopted: int  # files found with no count, now counted as unreferenced
    removed: int  # unreferenced files removed


def sweep(
    database: Database, store: KeyframeStore, orphan_seconds: float = ORPHAN_SECONDS
) -> Swept:
    # Folders first, spaces second: a folder only appears once its space is committed, so a
    # folder whose space is missing from the later read belongs to a deleted space.
    folders = store.spaces()
    with database.unit_of_work(write=False) as session:
        live = set(SpaceRepository(session).names())
    gone = [space_id for space_id in folders if space_id not in live]
    for space_id in gone:
        store.drop_space(space_id)
    adopted = 0
    for space_id in folders:
        if space_id not in live:
            continue
        idle = set(store.idle(space_id, orphan_seconds))
        if not idle:
            continue
        with database.unit_of_work() as session:
            repository = KeyframeRepository(session)
            orphans = idle - repository.counted(space_id)
            repository.adopt(space_id, orphans)
        adopted += len(orphans)
    swept = Swept(len(gone), adopted, release_unreferenced(database, store))
    if swept.spaces or swept.removed:
        log.info("keyframes swept: %s", swept)
    return swept
