from __future__ import annotations

from fastapi import APIRouter, Response, status

from service.api.bodies import CheckedBodies
from service.api.deps import Cursor, IfMatch, Limit, PrincipalDep, RuntimeDep, WorkDep, errors
from service.operations import spaces
from service.schemas.common import Page
from service.schemas.space import SpaceCreate, SpaceRead, SpaceUpdate

router = APIRouter(prefix="/v1/spaces", tags=["spaces"], route_class=CheckedBodies)


@router.post(
    "", status_code=status.HTTP_201_CREATED, operation_id="createSpace", responses=errors(403, 409)
)
def create_space(
    body: SpaceCreate, work: WorkDep, who: PrincipalDep, state: RuntimeDep, response: Response
) -> SpaceRead:
    with work as db:
        defaults: dict[str, object] = {
            "reflection": state.settings.reflection,
            "embedder": state.settings.embedder,
        }
        space = spaces.create(db, who, body, defaults, state.endpoints)
        response.headers["ETag"] = spaces.etag(space)
        return spaces.read(space)


@router.get("", operation_id="listSpaces", responses=errors(403))
def list_spaces(
    work: WorkDep, who: PrincipalDep, cursor: Cursor = None, limit: Limit = 100
) -> Page[SpaceRead]:
    with work as db:
        return spaces.page(db, who, cursor, limit)


@router.get("/{space}", operation_id="getSpace", responses=errors(403, 404))
def get_space(space: str, work: WorkDep, who: PrincipalDep, response: Response) -> SpaceRead:
    with work as db:
        found = spaces.get(db, who, space)
        response.headers["ETag"] = spaces.etag(found)
        return spaces.read(found)


@router.patch("/{space}", operation_id="updateSpace", responses=errors(403, 404, 412))
def update_space(
    space: str,
    body: SpaceUpdate,
    work: WorkDep,
    who: PrincipalDep,
    response: Response,
    state: RuntimeDep,
    if_match: IfMatch = None,
) -> SpaceRead:
    with work as db:
        found = spaces.update(db, who, space, body, if_match, state.endpoints)
        response.headers["ETag"] = spaces.etag(found)
        return spaces.read(found)


@router.delete(
    "/{space}",
    status_code=status.HTTP_204_NO_CONTENT,
    operation_id="deleteSpace",
    responses=errors(403, 404),
)
def delete_space(space: str, work: WorkDep, who: PrincipalDep, state: RuntimeDep) -> None:
    with work as db:
        gone = spaces.delete(db, who, space)
    # After the commit: the id is never given again, so nothing can come to need the files.
    state.keyframes.drop_space(gone)
