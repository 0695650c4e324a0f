"""Export and import of rules: prior knowledge for a new deployment, and backups."""

from __future__ import annotations

from datetime import datetime
from typing import Any

from sqlalchemy.orm import Session

from service.auth import Permission, Principal
from service.db.base import utcnow
from service.errors import Invalid
from service.models import Rule, RuleChange
from service.operations.common import space_for
from service.operations.rules import current_importance, read, row_values
from service.repositories.rules import RuleHistoryRepository, RuleRepository
from service.repositories.spaces import SpaceRepository
from service.schemas.rule import ChangeRecord, ImportResult, RuleRecord, Transfer

EXPORTED_HYPOTHESES = ("testing", "refuted")


def _as_record(rule: Rule, full: bool) -> RuleRecord:
    return RuleRecord(
        id=rule.id if full else None,
        source=rule.source if full else None,
        type=rule.type,
        statement=rule.statement,
        trigger_conditions=rule.trigger_conditions,
        evidence=rule.evidence,
        actions=list(rule.actions),
        when=rule.when,
        expect=rule.expect,
        arms=rule.arms,
        confidence=rule.confidence,
        importance=max(current_importance(rule), 1e-6),
        pinned=rule.pinned,
        support=rule.support,
        contradict=rule.contradict,
        status=rule.status,
    )


def export(session: Session, principal: Principal, space_name: str, full: bool = False) -> Transfer:
    space = space_for(session, principal, space_name, Permission.TRANSFER)
    repository = RuleRepository(session)
    history = RuleHistoryRepository(session).of_space(space.id) if full else []
    return Transfer(
        space=space.name,
        exported_at=utcnow(),
        history=[ChangeRecord.model_validate(h, from_attributes=True) for h in history],
        principles=[_as_record(r, full) for r in repository.of_tier(space.id, "principle")],
        hypotheses=[
            _as_record(r, full)
            for r in repository.of_tier(space.id, "hypothesis")
            if r.status in EXPORTED_HYPOTHESES
        ],
    )


def import_rules(
    session: Session, principal: Principal, space_name: str, body: Transfer, max_items: int
) -> ImportResult:
    space = space_for(session, principal, space_name, Permission.TRANSFER)
    total = len(body.principles) + len(body.hypotheses)
    if total > max_items:
        raise Invalid(f"at most {max_items} rules in one import, got {total}; split the file")
    rules = RuleRepository(session)
    seen = set(rules.fingerprints(space.id))
    rows: list[dict[str, Any]] = []
    skipped = 0
    counts = {"principle": 0, "hypothesis": 0}
    now = utcnow()
    lists = (
        ("principle", "principles", body.principles),
        ("hypothesis", "hypotheses", body.hypotheses),
    )
    wanted_ids = {i.id for _, _, items in lists for i in items if i.id}
    taken = rules.existing_ids(wanted_ids)
    renamed: dict[str, str] = {}
    for tier, field, items in lists:
        for index, item in enumerate(items):
            try:
                values = row_values(space, tier, item, item.source or "import")
            except Invalid as error:
                raise Invalid(f"{field}[{index}].{error.detail}") from None
            if values["fingerprint"] in seen:
                skipped += 1
                continue
            if item.id and item.id not in taken:
                values["id"] = item.id
                taken.add(item.id)
            if item.id:
                renamed[item.id] = values["id"]
            seen.add(values["fingerprint"])
            rows.append(values)
            counts[tier] += 1
    rules.bulk_add(rows)
    _restore_history(session, space.id, body, renamed, principal.key_id, now)
    history: list[dict[str, Any]] = []
    for values in rows:
        after = read(Rule(**values)).model_dump(mode="json", exclude={"probe_due"})
        history.append(
            {
                "space_id": space.id,
                "rule_id": values["id"],
                "change": "import",
                "key_id": principal.key_id,
                "before": None,
                "after": after,
                "at": now,
            }
        )
    RuleHistoryRepository(session).bulk_add(history)
    if rows:
        SpaceRepository(session).touch_rules(space.id)
    return ImportResult(
        principles=counts["principle"],
        hypotheses=counts["hypothesis"],
        skipped=skipped,
        ids=[v["id"] for v in rows],
    )


def _restore_history(
    session: Session,
    space_id: int,
    body: Transfer,
    renamed: dict[str, str],
    importer: str,
    at: datetime,
) -> None:
    """A backup's history comes back pointed at the rules' ids in this space, each row marked
    imported: its key and time are what the file says, never a change made here. A row about
    a rule that exists but did not come with this import is not the file's to write."""
    if not body.history:
        return
    foreign = {h.rule_id for h in body.history} - renamed.keys()
    existing = RuleRepository(session).existing_ids(foreign)
    kept = [
        RuleChange(
            space_id=space_id,
            rule_id=renamed.get(h.rule_id, h.rule_id),
            change=h.change,
            key_id=h.key_id,
            before=h.before,
            after=h.after,
            at=h.at,
        )
        for h in body.history
        if h.rule_id not in existing
    ]
    RuleHistoryRepository(session).add_imported(kept, importer, at)
