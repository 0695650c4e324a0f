from __future__ import annotations

from collections.abc import Collection, Sequence
from dataclasses import dataclass
from datetime import datetime
from typing import Any

from sqlalchemy import func, insert, select, tuple_
from sqlalchemy.orm import Session

from service.models import ImportedChange, Rule, RuleChange

SERVED = (("principle", "active"), ("hypothesis", "testing"))
# How a rule listing can be ordered: "created" oldest first, the others largest first; ties
# fall back on the id, so every order is total and a page's last row is a keyset cursor.
SORTS = ("created", "confidence", "support", "contradict", "updated")
_COLUMNS = {
    "created": Rule.created_at,
    "confidence": Rule.confidence,
    "support": Rule.support,
    "contradict": Rule.contradict,
    "updated": Rule.updated_at,
}


def sort_value(rule: Rule, sort: str) -> Any:
    """The value of ``rule`` a listing in ``sort`` order is keyed on."""
    return getattr(rule, _COLUMNS[sort].key)


@dataclass(frozen=True, slots=True)
class RuleWindow:
    id: str
    recent: tuple[bool, ...]
    attributed_through: int


class RuleRepository:
    def __init__(self, session: Session) -> None:
        self.session = session

    def locked(self, ids: Collection[str]) -> dict[str, Rule]:
        if not ids:
            return {}
        rows = self.session.scalars(select(Rule).where(Rule.id.in_(ids)).with_for_update())
        return {rule.id: rule for rule in rows}

    def windows(self, space_id: int, ids: Collection[str]) -> list[RuleWindow]:
        """What a demotion test reads of the served principles among ``ids``: their recent
        window and how far they have been judged, without loading whole rows."""
        if not ids:
            return []
        rows = self.session.execute(
            select(Rule.id, Rule.recent, Rule.attributed_through).where(
                Rule.id.in_(ids),
                Rule.space_id == space_id,
                Rule.tier == "principle",
                Rule.status == "active",
                Rule.pinned.is_(False),
            )
        )
        return [RuleWindow(str(i), tuple(bool(x) for x in r), int(a)) for i, r, a in rows]

    def get(self, space_id: int, rule_id: str, *, lock: bool = False) -> Rule | None:
        query = select(Rule).where(Rule.space_id == space_id, Rule.id == rule_id)
        if lock:
            query = query.with_for_update()
        return self.session.scalars(query).one_or_none()

    def page(
        self,
        space_id: int,
        tier: str,
        status: str | None,
        action_type: str | None,
        after: tuple[Any, str] | None,
        limit: int,
        sort: str = "created",
    ) -> Sequence[Rule]:
        """A page of a tier's rules in ``sort`` order, starting after the (value, id) key."""
        column = _COLUMNS[sort]
        query = select(Rule).where(Rule.space_id == space_id)
        if tier == "hypothesis" and status == "promoted":
            # Promoted hypotheses live on as principles; list those that came that way.
            query = query.where(Rule.tier == "principle", Rule.promoted_episode.is_not(None))
        else:
            query = query.where(Rule.tier == tier)
            if status is not None:
                query = query.where(Rule.status == status)
        if sort == "created":
            if after is not None:
                query = query.where(tuple_(column, Rule.id) > tuple_(*after))
            query = query.order_by(column, Rule.id)
        else:
            if after is not None:
                query = query.where(tuple_(column, Rule.id) < tuple_(*after))
            query = query.order_by(column.desc(), Rule.id.desc())
        if action_type is None:
            return self.session.scalars(query.limit(limit)).all()
        # Actions live in a JSON list; filter in Python, reading ahead in bounded chunks.
        found: list[Rule] = []
        for rule in self.session.scalars(query.execution_options(yield_per=500)):
            if not rule.actions or action_type in rule.actions:
                found.append(rule)
                if len(found) == limit:
                    break
        return found

    def served(self, space_id: int) -> Sequence[Rule]:
        """Active principles and hypotheses under test: what a planner can be shown."""
        return self.session.scalars(
            select(Rule).where(
                Rule.space_id == space_id, tuple_(Rule.tier, Rule.status).in_(SERVED)
            )
        ).all()

    def vitals(self, space_id: int) -> dict[str, tuple[float, int]]:
        """Importance and last reinforced episode of each served rule: what reinforcement
        changes without changing the space's rules revision."""
        rows = self.session.execute(
            select(Rule.id, Rule.importance, Rule.reinforced_episode).where(
                Rule.space_id == space_id, tuple_(Rule.tier, Rule.status).in_(SERVED)
            )
        )
        return {str(i): (float(imp), int(ep)) for i, imp, ep in rows}

    def statements(self, space_id: int) -> list[str]:
        return list(self.session.scalars(select(Rule.statement).where(Rule.space_id == space_id)))

    def by_ids(self, space_id: int, ids: Collection[str]) -> Sequence[Rule]:
        if not ids:
            return []
        return self.session.scalars(
            select(Rule).where(Rule.space_id == space_id, Rule.id.in_(ids))
        ).all()

    def of_tier(self, space_id: int, tier: str) -> Sequence[Rule]:
        return self.session.scalars(
            select(Rule)
            .where(Rule.space_id == space_id, Rule.tier == tier)
            .order_by(Rule.created_at, Rule.id)
        ).all()

    def decay_inputs(self, space_id: int) -> list[tuple[str, float, bool, int]]:
        rows = self.session.execute(
            select(Rule.id, Rule.importance, Rule.pinned, Rule.reinforced_episode).where(
                Rule.space_id == space_id, Rule.tier == "principle", Rule.status == "active"
            )
        )
        return [(str(i), float(imp), bool(pin), int(r)) for i, imp, pin, r in rows]

    def reinforcement_state(
        self, space_id: int, ids: Collection[str]
    ) -> list[tuple[str, float, int, bool]]:
        # By primary key alone: with the space and tier in the WHERE clause SQLite walks the
        # (space, tier, status) index, every principle of the space, for each request.
        rows = self.session.execute(
            select(
                Rule.id,
                Rule.importance,
                Rule.reinforced_episode,
                Rule.pinned,
                Rule.space_id,
                Rule.tier,
            ).where(Rule.id.in_(ids))
        )
        return [
            (str(i), float(imp), int(r), bool(p))
            for i, imp, r, p, space, tier in rows
            if space == space_id and tier == "principle"
        ]

    def existing_ids(self, ids: Collection[str]) -> set[str]:
        if not ids:
            return set()
        return set(self.session.scalars(select(Rule.id).where(Rule.id.in_(ids))))

    def with_fingerprint(
        self, space_id: int, fingerprint: str, other_than: str | None = None
    ) -> str | None:
        """The id of another rule in the space that says the same thing (indexed lookup)."""
        query = select(Rule.id).where(Rule.space_id == space_id, Rule.fingerprint == fingerprint)
        if other_than is not None:
            query = query.where(Rule.id != other_than)
        found = self.session.scalar(query.limit(1))
        return None if found is None else str(found)

    def fingerprints(self, space_id: int) -> dict[str, str]:
        rows = self.session.execute(
            select(Rule.fingerprint, Rule.id).where(Rule.space_id == space_id)
        )
        return {str(fingerprint): str(rule_id) for fingerprint, rule_id in rows}

    def refuted(self, space_id: int) -> tuple[set[str], set[str]]:
        """The fingerprints of the space's refuted rules, and the action types they speak of."""
        rows = self.session.execute(
            select(Rule.fingerprint, Rule.actions).where(
                Rule.space_id == space_id, Rule.status == "refuted"
            )
        )
        fingerprints: set[str] = set()
        actions: set[str] = set()
        for fingerprint, spoken in rows:
            fingerprints.add(str(fingerprint))
            actions.update(str(action) for action in spoken or ())
        return fingerprints, actions

    def add(self, rule: Rule) -> Rule:
        self.session.add(rule)
        self.session.flush()
        return rule

    def bulk_add(self, rows: Sequence[dict[str, Any]]) -> None:
        if rows:
            self.session.execute(insert(Rule), list(rows))

    def delete(self, rule: Rule) -> None:
        self.session.delete(rule)
        self.session.flush()

    def counts(self, space_id: int) -> dict[tuple[str, str], int]:
        rows = self.session.execute(
            select(Rule.tier, Rule.status, func.count(Rule.id))
            .where(Rule.space_id == space_id)
            .group_by(Rule.tier, Rule.status)
        )
        return {(tier, status): int(count) for tier, status, count in rows}

    def promoted_count(self, space_id: int) -> int:
        return int(
            self.session.scalar(
                select(func.count(Rule.id)).where(
                    Rule.space_id == space_id, Rule.promoted_episode.is_not(None)
                )
            )
            or 0
        )

    def pinned_count(self, space_id: int) -> int:
        return int(
            self.session.scalar(
                select(func.count(Rule.id)).where(Rule.space_id == space_id, Rule.pinned.is_(True))
            )
            or 0
        )

    def counts_all_spaces(self) -> list[tuple[int, str, str, int]]:
        rows = self.session.execute(
            select(Rule.space_id, Rule.tier, Rule.status, func.count(Rule.id)).group_by(
                Rule.space_id, Rule.tier, Rule.status
            )
        )
        return [(int(s), t, st, int(c)) for s, t, st, c in rows]


class RuleHistoryRepository:
    def __init__(self, session: Session) -> None:
        self.session = session

    def add(self, change: RuleChange) -> None:
        self.session.add(change)

    def bulk_add(self, rows: Sequence[dict[str, Any]]) -> None:
        if rows:
            self.session.execute(insert(RuleChange), list(rows))

    def add_imported(self, changes: Sequence[RuleChange], by: str | None, at: datetime) -> None:
        """History rows that came from an import, each marked as such."""
        if not changes:
            return
        self.session.add_all(changes)
        self.session.flush()
        self.session.execute(
            insert(ImportedChange),
            [{"history_id": c.id, "imported_by": by, "imported_at": at} for c in changes],
        )

    def imported(self, ids: Collection[int]) -> set[int]:
        """Which of these history rows came from an import."""
        if not ids:
            return set()
        return set(
            self.session.scalars(
                select(ImportedChange.history_id).where(ImportedChange.history_id.in_(ids))
            )
        )

    def page(
        self, space_id: int, rule_id: str, after: int | None, limit: int
    ) -> Sequence[RuleChange]:
        query = select(RuleChange).where(
            RuleChange.space_id == space_id, RuleChange.rule_id == rule_id
        )
        if after is not None:
            query = query.where(RuleChange.id > after)
        return self.session.scalars(query.order_by(RuleChange.id).limit(limit)).all()

    def of_space(self, space_id: int) -> Sequence[RuleChange]:
        return self.session.scalars(
            select(RuleChange).where(RuleChange.space_id == space_id).order_by(RuleChange.id)
        ).all()

    def exists_for(self, space_id: int, rule_id: str) -> bool:
        found = self.session.scalar(
            select(RuleChange.id)
            .where(RuleChange.space_id == space_id, RuleChange.rule_id == rule_id)
            .limit(1)
        )
        return found is not None
