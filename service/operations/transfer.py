"""Export and import of rules: prior knowledge for a new deployment, and backups."""

from __future__ import annotations

from typing import Any

from sqlalchemy.orm import Session

from service.auth import Permission, Principal
from service.db.base import utcnow
from service.errors import Invalid
from service.models import Rule
from service.operations.common import space_for
from service.operations.rules import read, row_values
from service.repositories.rules import RuleHistoryRepository, RuleRepository
from service.schemas.rule import ImportResult, RuleCreate, Transfer

EXPORTED_HYPOTHESES = ("testing", "refuted")


def _as_create(rule: Rule) -> RuleCreate:
    return RuleCreate(
        type=rule.type,
        statement=rule.statement,
        trigger_conditions=rule.trigger_conditions,
        evidence=rule.evidence,
        actions=list(rule.actions),
        when=rule.when,
        expect=rule.expect,
        arms=rule.arms,
        confidence=rule.confidence,
        importance=max(rule.importance, 1e-6),
        pinned=rule.pinned,
        support=rule.support,
        contradict=rule.contradict,
        status=rule.status,
    )


def export(session: Session, principal: Principal, space_name: str) -> Transfer:
    space = space_for(session, principal, space_name, Permission.TRANSFER)
    repository = RuleRepository(session)
    return Transfer(
        space=space.name,
        exported_at=utcnow(),
        principles=[_as_create(r) for r in repository.of_tier(space.id, "principle")],
        hypotheses=[
            _as_create(r)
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
    history: list[dict[str, Any]] = []
    skipped = 0
    counts = {"principle": 0, "hypothesis": 0}
    now = utcnow()
    lists = (
        ("principle", "principles", body.principles),
        ("hypothesis", "hypotheses", body.hypotheses),
    )
    for tier, field, items in lists:
        for index, item in enumerate(items):
            try:
                values = row_values(space, tier, item, "import")
            except Invalid as error:
                raise Invalid(f"{field}[{index}].{error.detail}") from None
            if values["fingerprint"] in seen:
                skipped += 1
                continue
            seen.add(values["fingerprint"])
            rows.append(values)
            counts[tier] += 1
    rules.bulk_add(rows)
    for values in rows:
        after = read(Rule(**values)).model_dump(mode="json")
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
    return ImportResult(
        principles=counts["principle"],
        hypotheses=counts["hypothesis"],
        skipped=skipped,
        ids=[v["id"] for v in rows],
    )
