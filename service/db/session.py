"""Units of work: one session per request or job, committed in one place."""

from __future__ import annotations

from collections.abc import Callable, Iterator, Mapping, Sequence
from contextlib import contextmanager
from dataclasses import dataclass, field

from sqlalchemy import Engine
from sqlalchemy.orm import Session, sessionmaker

from service.db.engine import WRITE_OPTION

_CHANGED = "physmem.changed_spaces"
_DELETED = "physmem.deleted_spaces"
_PATCHED = "physmem.patched_spaces"


@dataclass(frozen=True)
class Committed:
    """The spaces a committed write changed (rules, clock or config) or deleted."""

    changed: frozenset[int]
    deleted: frozenset[int]
    # Spaces whose rules this write changed by a known few rows: the rules revision it moved
    # them to (from the one before), and those rows as committed. A process holding the
    # space's snapshot at the revision before may patch it rather than build it again.
    patched: Mapping[int, tuple[int, tuple[object, ...]]] = field(default_factory=dict)


def note_patch(session: Session, space_id: int, revision: int, rows: Sequence[object]) -> None:
    """Record that this transaction moved a space's rules to ``revision`` (from the one
    before) by changing exactly ``rows``, and nothing else of its rules."""
    session.info.setdefault(_PATCHED, {})[space_id] = (revision, tuple(rows))


def note_changed(session: Session, space_id: int, *, deleted: bool = False) -> None:
    """Record that this transaction changes what a space serves, so that the process's
    caches drop their copy once the transaction commits."""
    session.info.setdefault(_CHANGED, set()).add(space_id)
    if deleted:
        session.info.setdefault(_DELETED, set()).add(space_id)


class Database:
    """Hands out read and write sessions; only ``unit_of_work`` commits."""

    def __init__(self, engine: Engine) -> None:
        self.engine = engine
        self._committed: list[Callable[[Committed], None]] = []
        self._read = sessionmaker(bind=engine, expire_on_commit=False, autoflush=False)
        self._write = sessionmaker(
            bind=engine.execution_options(**{WRITE_OPTION: True}),
            expire_on_commit=False,
            autoflush=False,
        )

    @contextmanager
    def unit_of_work(self, *, write: bool = True) -> Iterator[Session]:
        session = (self._write if write else self._read)()
        try:
            yield session
            if write:
                session.commit()
                changed = session.info.pop(_CHANGED, None)
                deleted = session.info.pop(_DELETED, set())
                patched = session.info.pop(_PATCHED, {})
                if changed:
                    committed = Committed(frozenset(changed), frozenset(deleted), patched)
                    for listener in self._committed:
                        listener(committed)
            else:
                session.rollback()
        except BaseException:
            session.rollback()
            for key in (_CHANGED, _DELETED, _PATCHED):
                session.info.pop(key, None)
            raise
        finally:
            session.close()

    def on_commit(self, listener: Callable[[Committed], None]) -> None:
        """Call ``listener`` after each committed write that changed some space."""
        self._committed.append(listener)

    def dispose(self) -> None:
        self.engine.dispose()
