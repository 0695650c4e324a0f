from __future__ import annotations

from pydantic import BaseModel, Field

from service.schemas.report import ConsolidationReportRead


class TierCounts(BaseModel):
    experiences: int
    experiences_folded: int
    hypotheses_testing: int
    hypotheses_promoted: int
    hypotheses_refuted: int
    principles_active: int
    principles_retired: int
    principles_pinned: int
    consequences: int = Field(description="Links from an outcome to the action it blames")
    consequences_inferred: int = Field(description="Of those, linked by the space's hindsight")
    probes_taken: int = Field(description="Experiences reported as a probe of a rule")


class EpisodeResonance(BaseModel):
    episode: str
    number: int
    success: bool
    experiences: int
    mean_rho: float | None


class ReflectionUsage(BaseModel):
    """What the reflection model spent over the cycles listed in ``reports`` (each report's
    ``details.llm`` has the figures of its own cycle)."""

    cycles: int
    requests: int
    prompt_tokens: int
    completion_tokens: int
    images: int
    seconds: float
    rejected: dict[str, int]
    failed: dict[str, int]
    fallbacks: int


class StatsRead(BaseModel):
    space: str
    episodes_ended: int
    pending_surprises: int
    tiers: TierCounts
    resonance: list[EpisodeResonance]
    reports: list[ConsolidationReportRead]
    reflection: ReflectionUsage
