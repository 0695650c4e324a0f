from __future__ import annotations

from fastapi import APIRouter, status

from service.api.bodies import CheckedBodies
from service.api.deps import Cursor, Limit, PrincipalDep, RuntimeDep, WorkDep, errors
from service.operations import keys
from service.schemas.common import Page
from service.schemas.key import KeyCreate, KeyCreated, KeyRead

router = APIRouter(prefix="/v1/keys", tags=["keys"], route_class=CheckedBodies)


@router.post(
    "", status_code=status.HTTP_201_CREATED, operation_id="createKey", responses=errors(403)
)
def create_key(body: KeyCreate, work: WorkDep, who: PrincipalDep) -> KeyCreated:
    """A new key; the secret is in this answer only and is stored hashed."""
    with work as db:
        return keys.create(db, who, body)


@router.get("", operation_id="listKeys", responses=errors(403))
def list_keys(
    work: WorkDep, who: PrincipalDep, cursor: Cursor = None, limit: Limit = 100
) -> Page[KeyRead]:
    with work as db:
        return keys.page(db, who, cursor, limit)


@router.delete(
    "/{key_id}",
    status_code=status.HTTP_204_NO_CONTENT,
    operation_id="revokeKey",
    responses=errors(403, 404, 409),
)
def revoke_key(key_id: str, work: WorkDep, who: PrincipalDep, state: RuntimeDep) -> None:
    with work as db:
        keys.revoke(db, who, key_id)
        state.authenticator.forget()
