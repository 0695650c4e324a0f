"""Units of work: one session per request or job, committed in one place."""

from __future__ import annotations

from collections.abc import Callable, Iterator
from contextlib import contextmanager

from sqlalchemy import Engine
from sqlalchemy.orm import Session, sessionmaker

from service.db.engine import WRITE_OPTION

_CHANGED = "physmem.changed_spaces"


def note_changed(session: Session, space_id: int) -> None:
    """Record that this transaction changes what a space serves (its rules, clock or config),
    so that the process's caches drop their copy once the transaction commits."""
    session.info.setdefault(_CHANGED, set()).add(space_id)


class Database:
    """Hands out read and write sessions; only ``unit_of_work`` commits."""

    def __init__(self, engine: Engine) -> None:
        self.engine = engine
        self._committed: list[Callable[[frozenset[int]], None]] = []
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
                if changed:
                    for listener in self._committed:
                        listener(frozenset(changed))
            else:
                session.rollback()
        except BaseException:
            session.rollback()
            raise
        finally:
            session.close()

    def on_commit(self, listener: Callable[[frozenset[int]], None]) -> None:
        """Call ``listener`` with the ids of the spaces a committed write changed."""
        self._committed.append(listener)

    def dispose(self) -> None:
        self.engine.dispose()
