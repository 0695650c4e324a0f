"""Spaces: a task card and the loop's configuration (DESIGN section 4)."""

from __future__ import annotations

from datetime import datetime
from typing import Literal, Self

from pydantic import BaseModel, ConfigDict, Field, HttpUrl, model_validator

from service.schemas.common import SpaceName, Strict


class TaskCard(Strict):
    name: str = Field(min_length=1, max_length=200)
    description: str = Field(default="", max_length=4000)
    actions: list[str] = Field(default_factory=list, max_length=100)
    key_properties: list[str] = Field(default_factory=list, max_length=200)


class OpenAIReflection(Strict):
    """An OpenAI-compatible chat-completions endpoint for the ``openai`` drafter.

    The key is never stored: ``api_key_env`` names an environment variable of the service
    that holds it (unset for local servers that need none).
    """

    base_url: HttpUrl = Field(
        description="Ends before /chat/completions, e.g. http://host/v1; must be on the "
        "service's PHYSMEM_REFLECTION_BASE_URLS"
    )
    model: str = Field(min_length=1, max_length=200)
    api_key_env: str | None = Field(
        default=None,
        pattern=r"^[A-Za-z_][A-Za-z0-9_]{0,127}$",
        description="Env var with the key; its name must start with PHYSMEM_LLM_",
    )
    timeout_seconds: float = Field(default=60.0, gt=0, le=600)
    max_retries: int = Field(default=2, ge=0, le=10)
    backoff_seconds: float = Field(default=0.5, ge=0, le=60)
    max_concurrency: int = Field(default=2, ge=1, le=64)
    max_tokens: int = Field(default=1200, ge=64, le=32_000)
    temperature: float = Field(default=0.0, ge=0, le=2)
    json_mode: bool = Field(default=True, description="Send response_format json_object")
    vision: bool = Field(default=False, description="Attach keyframes as image parts")
    max_images_per_cycle: int = Field(default=8, ge=0, le=64)
    samples_per_cluster: int = Field(default=4, ge=3, le=5)
    max_clusters_per_cycle: int = Field(default=8, ge=1, le=100)
    fallback: Literal["induction", "none"] = Field(
        default="induction", description="What drafts when the endpoint cannot be reached"
    )


class Hindsight(Strict):
    """How the service links a failure to the earlier action it is blamed on (DESIGN 3b):
    a failed experience whose ``symbolic_state[blame_key]`` names objects is caused by the
    latest earlier successful experience of its episode whose ``symbolic_state[object_key]``
    (or ``action.args[object_key]``) is one of them."""

    blame_key: str = Field(min_length=1, max_length=100, examples=["target_blocked_by_colors"])
    object_key: str = Field(min_length=1, max_length=100, examples=["color"])


class SpaceConfig(Strict):
    """Hyperparameters (the paper's Appendix A), mechanism switches and backends."""

    # Frozen: one validated config is shared by every request of a space version.
    model_config = ConfigDict(extra="forbid", frozen=True)

    n_max: int = Field(default=3000, ge=10)
    folded_ttl_episodes: int = Field(default=100, ge=1)
    consolidation_interval_episodes: int = Field(default=50, ge=1)
    consolidation_tick_seconds: float = Field(default=15.0, gt=0)
    cluster_min_size: int = Field(default=2, ge=1)
    cluster_similarity: float = Field(default=0.6, gt=0, le=1)
    hypotheses_per_cluster: int = Field(default=2, ge=1, le=3)
    promote_confidence: float = Field(default=0.8, ge=0, le=1)
    promote_support: int = Field(default=3, ge=1)
    promote_accuracy: float = Field(default=0.85, ge=0, le=1)
    draft_accuracy: float | None = Field(
        default=None, ge=0.5, le=1, description="Purity a draft needs; default promote_accuracy"
    )
    promotion_test: Literal["bayes", "wilson"] = Field(
        default="bayes",
        description="bayes: the condition must change the outcome (promote_bayes_factor) and "
        "confidence, the measured reliability, clear promote_accuracy; wilson: the old gate, "
        "the paper's confidence update and a Wilson bound at promote_evidence_z",
    )
    promote_bayes_factor: float = Field(default=50.0, ge=1, le=1e6)
    refute_belief: float = Field(default=0.05, ge=0, lt=1)
    demote_belief: float = Field(default=0.25, ge=0, lt=1)
    reliability_memory: int = Field(
        default=50, ge=2, le=100_000, description="Observations a rule's reliability spans"
    )
    promote_evidence_z: float = Field(default=1.64, ge=0, le=5)
    refute_confidence: float = Field(default=0.3, ge=0, le=1)
    refute_contradictions: int = Field(default=2, ge=1)
    principles_in_prompt: int = Field(default=5, ge=0, le=50)
    hypotheses_in_prompt: int = Field(default=3, ge=0, le=50)
    decay_gamma: float = Field(default=0.995, gt=0, le=1)
    retire_importance: float = Field(default=0.2, ge=0, lt=1)
    demote_window: int = Field(default=5, ge=1)
    demote_contradictions: int = Field(default=3, ge=1)
    initial_confidence: float = Field(default=0.5, ge=0, le=1)
    hypothesis_ttl_episodes: int = Field(default=100, ge=1)
    hindsight: Hindsight | None = None
    probes: bool = True
    probe_after_episodes: int = Field(default=10, ge=1)
    probe_share: float = Field(default=0.05, ge=0, le=1)
    resonance: bool = True
    verification: bool = True
    forgetting: bool = True
    folding: bool = True
    working_memory: bool = True
    episodic: bool = True
    reflection: Literal["induction", "openai"] = "induction"
    embedder: Literal["hashing", "minilm"] = "hashing"
    openai: OpenAIReflection | None = None

    @model_validator(mode="after")
    def _backend_configured(self) -> Self:
        if self.reflection == "openai" and self.openai is None:
            raise ValueError("reflection 'openai' needs an 'openai' block (base_url, model)")
        return self


class SpaceConfigPatch(Strict):
    """Any subset of :class:`SpaceConfig`; the fields given replace the current ones."""

    n_max: int | None = Field(default=None, ge=10)
    folded_ttl_episodes: int | None = Field(default=None, ge=1)
    consolidation_interval_episodes: int | None = Field(default=None, ge=1)
    consolidation_tick_seconds: float | None = Field(default=None, gt=0)
    cluster_min_size: int | None = Field(default=None, ge=1)
    cluster_similarity: float | None = Field(default=None, gt=0, le=1)
    hypotheses_per_cluster: int | None = Field(default=None, ge=1, le=3)
    promote_confidence: float | None = Field(default=None, ge=0, le=1)
    promote_support: int | None = Field(default=None, ge=1)
    promote_accuracy: float | None = Field(default=None, ge=0, le=1)
    draft_accuracy: float | None = Field(default=None, ge=0.5, le=1)
    promotion_test: Literal["bayes", "wilson"] | None = None
    promote_bayes_factor: float | None = Field(default=None, ge=1, le=1e6)
    refute_belief: float | None = Field(default=None, ge=0, lt=1)
    demote_belief: float | None = Field(default=None, ge=0, lt=1)
    reliability_memory: int | None = Field(default=None, ge=2, le=100_000)
    promote_evidence_z: float | None = Field(default=None, ge=0, le=5)
    refute_confidence: float | None = Field(default=None, ge=0, le=1)
    refute_contradictions: int | None = Field(default=None, ge=1)
    principles_in_prompt: int | None = Field(default=None, ge=0, le=50)
    hypotheses_in_prompt: int | None = Field(default=None, ge=0, le=50)
    decay_gamma: float | None = Field(default=None, gt=0, le=1)
    retire_importance: float | None = Field(default=None, ge=0, lt=1)
    demote_window: int | None = Field(default=None, ge=1)
    demote_contradictions: int | None = Field(default=None, ge=1)
    initial_confidence: float | None = Field(default=None, ge=0, le=1)
    hypothesis_ttl_episodes: int | None = Field(default=None, ge=1)
    hindsight: Hindsight | None = None
    probes: bool | None = None
    probe_after_episodes: int | None = Field(default=None, ge=1)
    probe_share: float | None = Field(default=None, ge=0, le=1)
    resonance: bool | None = None
    verification: bool | None = None
    forgetting: bool | None = None
    folding: bool | None = None
    working_memory: bool | None = None
    episodic: bool | None = None
    reflection: Literal["induction", "openai"] | None = None
    embedder: Literal["hashing", "minilm"] | None = None
    openai: OpenAIReflection | None = None


class SpaceCreate(Strict):
    name: SpaceName
    task: TaskCard
    config: SpaceConfigPatch = Field(default_factory=SpaceConfigPatch)


class SpaceUpdate(Strict):
    task: TaskCard | None = None
    config: SpaceConfigPatch | None = None


class SpaceRead(BaseModel):
    name: str
    task: TaskCard
    config: SpaceConfig
    episodes_ended: int
    pending_surprises: int
    version: int
    created_at: datetime
    updated_at: datetime
