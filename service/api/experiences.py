from __future__ import annotations

from typing import Annotated

from fastapi import APIRouter, Body, Path, Query, Response, status

from service.api.bodies import CheckedBodies
from service.api.deps import Cursor, Limit, PrincipalDep, RuntimeDep, WorkDep, errors
from service.operations import episodes, experiences, keyframes, recording
from service.repositories.experiences import ExperienceFilter
from service.schemas.common import Page
from service.schemas.episode import EpisodeEnd, EpisodeEndResult
from service.schemas.experience import (
    ExperienceBatch,
    ExperiencePost,
    ExperienceRead,
    RecordBatchResult,
    RecordResult,
)

router = APIRouter(prefix="/v1/spaces/{space}", tags=["experiences"], route_class=CheckedBodies)

REPLAYED = "Idempotent-Replayed"


@router.post(
    "/experiences",
    status_code=status.HTTP_201_CREATED,
    operation_id="recordExperiences",
    responses={
        **errors(403, 404, 409, 413),
        200: {
            "description": "Every experience was a retry: the first answers again",
            "model": RecordResult | RecordBatchResult,
        },
    },
)
def record_experiences(
    space: str,
    body: Annotated[ExperiencePost, Body()],
    who: PrincipalDep,
    state: RuntimeDep,
    response: Response,
) -> RecordResult | RecordBatchResult:
    """Store one experience, or a batch as `{"experiences": [...]}`; answers rho and surprise."""
    batch = isinstance(body, ExperienceBatch)
    items = body.experiences if isinstance(body, ExperienceBatch) else [body]
    # Images are decoded before the write transaction opens, so no lock waits on Pillow.
    frames = recording.check_keyframes(state.keyframes, items, who, space)
    # The operation runs its own two transactions: it decides before it takes the write lock.
    recorded = recording.record(
        state.database,
        who,
        space,
        items,
        state.settings.max_batch,
        state.served,
        state.keyframes,
        frames,
    )
    if recorded.created == 0:
        response.status_code = status.HTTP_200_OK
        response.headers[REPLAYED] = "true"
    surprises = sum(1 for r in recorded.results if r.surprise)
    state.metrics.experiences.labels(space).inc(recorded.created)
    state.metrics.surprises.labels(space).inc(surprises if recorded.created else 0)
    return RecordBatchResult(items=recorded.results) if batch else recorded.results[0]


@router.get("/experiences", operation_id="listExperiences", responses=errors(403, 404))
def list_experiences(
    space: str,
    work: WorkDep,
    who: PrincipalDep,
    episode: Annotated[str | None, Query(max_length=100)] = None,
    action_type: Annotated[str | None, Query(max_length=100)] = None,
    success: bool | None = None,
    folded: bool | None = None,
    cursor: Cursor = None,
    limit: Limit = 100,
) -> Page[ExperienceRead]:
    with work as db:
        where = ExperienceFilter(
            episode=episode, action_type=action_type, success=success, folded=folded
        )
        return experiences.page(db, who, space, where, cursor, limit)


@router.post(
    "/episodes/{episode}/end",
    operation_id="endEpisode",
    responses=errors(403, 404, 409),
)
def end_episode(
    space: str,
    episode: Annotated[str, Path(max_length=100, pattern=r"^[A-Za-z0-9._:-]+$")],
    body: EpisodeEnd,
    work: WorkDep,
    who: PrincipalDep,
    response: Response,
    state: RuntimeDep,
) -> EpisodeEndResult:
    """Tick the space's episode clock: decay, collection, and whether consolidation is due.
    Ending an episode again answers what the first end did."""
    with work as db:
        result, first = episodes.end(db, who, space, episode, body)
    if not first:
        response.headers[REPLAYED] = "true"
    elif result.collected:
        keyframes.release_unreferenced(state.database, state.keyframes)
    return result


@router.get(
    "/keyframes/{name}",
    operation_id="getKeyframe",
    response_class=Response,
    responses={
        **errors(403, 404),
        200: {
            "description": "The image, as stored",
            "content": {"image/png": {}, "image/jpeg": {}, "image/webp": {}},
        },
    },
)
def get_keyframe(
    space: str,
    name: Annotated[str, Path(max_length=80, pattern=r"^[0-9a-f]{64}\.(png|jpg|webp)$")],
    work: WorkDep,
    who: PrincipalDep,
    state: RuntimeDep,
) -> Response:
    """A keyframe an experience carried inline; its `observation.keyframes[].uri` links here."""
    with work as db:
        media_type, data = experiences.keyframe(db, who, space, name, state.keyframes)
    return Response(
        data, media_type=media_type, headers={"Cache-Control": "private, max-age=86400"}
    )
