from __future__ import annotations

from typing import Annotated

from fastapi import APIRouter, Query

from service.api.bodies import CheckedBodies
from service.api.deps import PrincipalDep, RuntimeDep, WorkDep, errors
from service.operations import transfer
from service.schemas.rule import ImportResult, Transfer

router = APIRouter(prefix="/v1/spaces/{space}", tags=["transfer"], route_class=CheckedBodies)


@router.get("/export", operation_id="exportRules", responses=errors(403, 404))
def export_rules(
    space: str,
    work: WorkDep,
    who: PrincipalDep,
    full: Annotated[bool, Query(description="Also ids, sources and history: a backup")] = False,
) -> Transfer:
    """Every principle and every testing or refuted hypothesis, as import takes them."""
    with work as db:
        return transfer.export(db, who, space, full)


@router.post("/import", operation_id="importRules", responses=errors(403, 404, 413))
def import_rules(
    space: str, body: Transfer, work: WorkDep, who: PrincipalDep, state: RuntimeDep
) -> ImportResult:
    """Add rules in bulk; rules the space already has (same type, actions, predicate) are
    skipped, so importing the same file twice adds nothing."""
    with work as db:
        return transfer.import_rules(db, who, space, body, state.settings.max_import)
