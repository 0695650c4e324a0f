"""Reading memory as a planner does, and running the loop by hand."""

from __future__ import annotations

from typing import Annotated

from fastapi import APIRouter, Query

from service.api.deps import PrincipalDep, RuntimeDep, WorkDep, errors
from service.operations import consolidation, context, stats
from service.schemas.context import ContextRead
from service.schemas.report import ConsolidationReportRead
from service.schemas.stats import StatsRead

router = APIRouter(prefix="/v1/spaces/{space}", tags=["memory"])


@router.get("/context", operation_id="getContext", responses=errors(403, 404))
def get_context(
    space: str,
    work: WorkDep,
    who: PrincipalDep,
    runtime: RuntimeDep,
    k: Annotated[int | None, Query(ge=0, le=50, description="Principles to serve")] = None,
    action_type: Annotated[str | None, Query(max_length=100)] = None,
    # Bounded so the whole request line stays under the HTTP parser's 80 KiB even when every
    # character is a percent-encoded 4-byte one.
    q: Annotated[str | None, Query(max_length=1000, description="Text to rank by")] = None,
    state: Annotated[
        str | None, Query(max_length=4000, description="The symbolic state as JSON")
    ] = None,
) -> ContextRead:
    """The rules that apply to this action and state, ranked, and the prompt block."""
    with work as db:
        return context.build(db, who, space, k, action_type, q, state, runtime.served)


@router.post("/consolidate", operation_id="consolidateSpace", responses=errors(403, 404, 409))
def consolidate_space(space: str, who: PrincipalDep, state: RuntimeDep) -> ConsolidationReportRead:
    """Run one consolidation cycle now and answer its report. The cycle manages its own
    transactions, so this route holds none while it runs."""
    with state.database.unit_of_work(write=False) as session:
        found = consolidation.authorize(session, who, space)
        space_id, name = found.id, found.name
    report = state.consolidator.run_now(space_id, name)
    return ConsolidationReportRead.model_validate(report, from_attributes=True)


@router.get("/stats", operation_id="getStats", responses=errors(403, 404))
def get_stats(space: str, work: WorkDep, who: PrincipalDep) -> StatsRead:
    """Counts per tier, resonance per episode, and the latest consolidation reports."""
    with work as db:
        return stats.stats(db, who, space)
