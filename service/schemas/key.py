from __future__ import annotations

from datetime import datetime
from typing import Literal

from pydantic import BaseModel, Field

from service.schemas.common import SpaceName, Strict

RoleName = Literal["robot", "planner", "operator", "admin"]


class KeyCreate(Strict):
    role: RoleName
    spaces: list[SpaceName] | None = Field(
        default=None, max_length=1000, description="Spaces the key may touch; null means all"
    )
    name: str = Field(default="", max_length=200)


class KeyRead(BaseModel):
    id: str
    prefix: str
    name: str
    role: RoleName
    spaces: list[str] | None
    created_by: str | None
    created_at: datetime


class KeyCreated(KeyRead):
    key: str = Field(description="The secret; shown once, never again")
