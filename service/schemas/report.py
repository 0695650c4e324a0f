from __future__ import annotations

from datetime import datetime
from typing import Any

from pydantic import BaseModel


class ConsolidationReportRead(BaseModel):
    id: int
    trigger: str
    episode: int
    clusters: int
    drafted: int
    promoted: int
    refuted: int
    demoted: int
    folded: int
    collected: int
    duration_ms: float
    details: dict[str, Any]
    started_at: datetime
