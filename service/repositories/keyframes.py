from __future__ import annotations

from collections import Counter
from collections.abc import Collection

from sqlalchemy import Table, bindparam, delete, select, tuple_, update
from sqlalchemy.dialects import postgresql, sqlite
from sqlalchemy.orm import Session

from service.models import StoredKeyframe

_BATCH = 500


class KeyframeRepository:
    """How many experiences refer to each keyframe file of a space."""

    def __init__(self, session: Session) -> None:
        self.session = session

    def _insert(self) -> sqlite.Insert | postgresql.Insert:
        if self.session.get_bind().dialect.name == "sqlite":
            return sqlite.insert(StoredKeyframe)
        return postgresql.insert(StoredKeyframe)

    def hold(self, space_id: int, names: Counter[str]) -> None:
        """Count new references. Each row stays locked until the transaction ends, so a
        sweep cannot remove the file under it."""
        if not names:
            return
        insert = self._insert()
        self.session.execute(
            insert.on_conflict_do_update(
                index_elements=[StoredKeyframe.space_id, StoredKeyframe.name],
                set_={"refs": StoredKeyframe.refs + insert.excluded.refs},
            ),
            [{"space_id": space_id, "name": n, "refs": c} for n, c in sorted(names.items())],
        )

    def release(self, space_id: int, names: Counter[str]) -> None:
        """References gone with deleted experiences."""
        if not names:
            return
        table = StoredKeyframe.__table__
        assert isinstance(table, Table)
        # On the table, not the entity: a plain executemany, not the ORM's bulk update.
        self.session.execute(
            update(table)
            .where(table.c.space_id == space_id, table.c.name == bindparam("file"))
            .values(refs=table.c.refs - bindparam("gone")),
            [{"file": n, "gone": c} for n, c in sorted(names.items())],
        )

    def adopt(self, space_id: int, names: Collection[str]) -> None:
        """Files no row counts (a write that never committed): counted as unreferenced, so
        the next release removes them unless a writer takes them first."""
        if not names:
            return
        self.session.execute(
            self._insert().on_conflict_do_nothing(),
            [{"space_id": space_id, "name": n, "refs": 0} for n in sorted(names)],
        )

    def counted(self, space_id: int) -> set[str]:
        rows = self.session.scalars(
            select(StoredKeyframe.name).where(StoredKeyframe.space_id == space_id)
        )
        return set(rows)

    def take_unreferenced(
        self, space_id: int | None = None, names: Collection[str] | None = None
    ) -> list[tuple[int, str]]:
        """Delete the rows of files nobody refers to and answer them. The rows stay locked
        until the transaction ends: remove the files before it commits."""
        query = select(StoredKeyframe.space_id, StoredKeyframe.name).where(StoredKeyframe.refs <= 0)
        if space_id is not None:
            query = query.where(StoredKeyframe.space_id == space_id)
        if names is not None:
            query = query.where(StoredKeyframe.name.in_(names))
        wanted = [(int(s), str(n)) for s, n in self.session.execute(query.limit(_BATCH))]
        if not wanted:
            return []
        # Deleted only if still unreferenced: a writer may have taken one since the select.
        taken = self.session.execute(
            delete(StoredKeyframe)
            .where(
                tuple_(StoredKeyframe.space_id, StoredKeyframe.name).in_(wanted),
                StoredKeyframe.refs <= 0,
            )
            .returning(StoredKeyframe.space_id, StoredKeyframe.name)
            .execution_options(synchronize_session=False)
        )
        return [(int(s), str(n)) for s, n in taken]
