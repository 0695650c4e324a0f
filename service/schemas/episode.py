from __future__ import annotations

from pydantic import BaseModel, Field

from service.schemas.common import Strict


class EpisodeEnd(Strict):
    success: bool
    score: float | None = Field(default=None, allow_inf_nan=False)


class EpisodeEndResult(BaseModel):
    episode: str
    number: int = Field(description="Place of this episode on the space's episode clock")
    experiences: int
    mean_rho: float | None
    decayed: int
    retired: int
    collected: int
    consolidation_due: bool
