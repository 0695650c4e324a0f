"""Reading memory as a planner does, and running the loop by hand."""

from __future__ import annotations

from typing import Annotated

from fastapi import APIRouter, Query, Request, Response
from fastapi.concurrency import run_in_threadpool

from service.api.deps import PrincipalDep, Runtime, RuntimeDep, WorkDep, errors, runtime_of
from service.auth import Principal
from service.operations import consolidation, context, stats
from service.schemas.context import ContextRead
from service.schemas.report import ConsolidationReportRead
from service.schemas.stats import StatsRead

router = APIRouter(prefix="/v1/spaces/{space}", tags=["memory"])


@router.get(
    "/context", operation_id="getContext", response_model=ContextRead, responses=errors(403, 404)
)
async def get_context(
    space: str,
    who: PrincipalDep,
    request: Request,
    k: Annotated[int | None, Query(ge=0, le=50, description="Principles to serve")] = None,
    action_type: Annotated[str | None, Query(max_length=100)] = None,
    # Bounded so the whole request line stays under the HTTP parser's 80 KiB even when every
    # character is a percent-encoded 4-byte one.
    q: Annotated[str | None, Query(max_length=1000, description="Text to rank by")] = None,
    state: Annotated[
        str | None, Query(max_length=4000, description="The symbolic state as JSON")
    ] = None,
) -> Response:
    """The rules that apply to this action and state, ranked, and the prompt block."""
    # Most reads are answered from this process's copy of the space, on the event loop; the
    # rest read the database on a worker thread (see service/operations/served.py).
    runtime = runtime_of(request)  # not a dependency: each costs ~30 us on this path
    served, heads = runtime.served, runtime.heads
    question = context.Question(k, action_type, q, state)
    answer = context.from_memory(who, space, question, served, heads)
    if answer is None:
        answer = await run_in_threadpool(_context_from_database, runtime, who, space, question)
    # Serialised once, here: the operation built and checked the model, so FastAPI's second
    # validation of the return value would only repeat that on the hottest path.
    return Response(answer.model_dump_json(), media_type="application/json")


def _context_from_database(
    runtime: Runtime, who: Principal, space: str, question: context.Question
) -> ContextRead:
    with runtime.database.unit_of_work(write=False) as db:
        return context.build(db, who, space, question, runtime.served, runtime.heads)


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
