"""Experiences (tier 1): what a robot tried and what happened."""

from __future__ import annotations

from datetime import datetime
from typing import Annotated, Any, Literal, Self

from pydantic import (
    BaseModel,
    BeforeValidator,
    ConfigDict,
    Discriminator,
    Field,
    Tag,
    model_validator,
)

from service.schemas.common import BoundedJSON, Strict, bounded


def _label(value: object) -> object:
    if isinstance(value, int) and not isinstance(value, bool):
        return str(value)
    return value


EpisodeLabel = Annotated[
    str,
    BeforeValidator(_label),
    Field(min_length=1, max_length=100, pattern=r"^[A-Za-z0-9._:-]+$", examples=["12"]),
]
ClientId = Annotated[
    str, Field(min_length=1, max_length=200, pattern=r"^[\x21-\x7e]+$", examples=["robot7-ep12-s3"])
]
RuleIds = Annotated[list[Annotated[str, Field(max_length=32)]], Field(max_length=100)]


class Action(BaseModel):
    model_config = ConfigDict(extra="forbid")

    type: str = Field(min_length=1, max_length=100, examples=["insert"])
    args: BoundedJSON = Field(default_factory=dict)
    text: str = Field(default="", max_length=2000)


class Outcome(BaseModel):
    model_config = ConfigDict(extra="forbid")

    success: bool
    reward: float | None = Field(default=None, allow_inf_nan=False)
    fail_tag: str | None = Field(default=None, max_length=100)
    error_code: int | None = Field(default=None, ge=-(2**31), lt=2**31)


MAX_KEYFRAMES = 8
# Base64 of the largest image the service accepts is bounded by the body limit as well.
MAX_KEYFRAME_BASE64 = 4 * 1024 * 1024


class Keyframe(Strict):
    """One image of the step: inline (base64, stored by the service) or a URI it keeps."""

    role: str = Field(default="frame", min_length=1, max_length=50, examples=["before"])
    data: str | None = Field(default=None, max_length=MAX_KEYFRAME_BASE64, description="base64")
    media_type: Literal["image/png", "image/jpeg", "image/webp"] | None = None
    uri: str | None = Field(default=None, max_length=2000, pattern=r"^(https?|file|s3|gs)://\S+$")

    @model_validator(mode="after")
    def _one_source(self) -> Self:
        if (self.data is None) == (self.uri is None):
            raise ValueError("a keyframe has either 'data' (base64) or 'uri', not both or none")
        return self


class Observation(BaseModel):
    """What the robot saw: ``keyframes`` plus any other bounded JSON fields."""

    model_config = ConfigDict(extra="allow")

    keyframes: list[Keyframe] = Field(default_factory=list, max_length=MAX_KEYFRAMES)

    @model_validator(mode="after")
    def _bounded_rest(self) -> Self:
        bounded(dict(self.model_extra or {}))
        return self


class ExperienceCreate(Strict):
    client_id: ClientId | None = Field(
        default=None, description="Makes the write idempotent within the space"
    )
    episode: EpisodeLabel
    step: int = Field(default=0, ge=0, lt=2**31)
    action: Action
    outcome: Outcome
    context: BoundedJSON = Field(default_factory=dict)
    symbolic_state: BoundedJSON = Field(default_factory=dict)
    observation: Observation = Field(default_factory=Observation)
    applied_principles: RuleIds = Field(default_factory=list)
    applied_hypotheses: RuleIds = Field(default_factory=list)
    caused_by: list[ClientId] = Field(
        default_factory=list,
        max_length=50,
        description="client_ids of earlier experiences of this episode (stored, or earlier in "
        "the same request) whose action this outcome is blamed on",
    )
    undoes: list[ClientId] = Field(
        default_factory=list,
        max_length=50,
        description="client_ids of earlier experiences of this episode whose effect this one "
        "reverses (taking out what was put in): their eventual outcome is a failure",
    )
    probe_of: str | None = Field(
        default=None,
        min_length=1,
        max_length=32,
        description="The rule whose probe this experience took (GET .../context answers them)",
    )


class ExperienceBatch(Strict):
    experiences: list[ExperienceCreate] = Field(min_length=1)


# Pydantic puts the chosen tag into error locations; clients see the body's own path instead.
POST_TAGS = frozenset({"single", "batch"})


def _body_kind(value: Any) -> str:
    return "batch" if isinstance(value, dict) and "experiences" in value else "single"


ExperiencePost = Annotated[
    Annotated[ExperienceCreate, Tag("single")] | Annotated[ExperienceBatch, Tag("batch")],
    Discriminator(_body_kind),
]


class RecordResult(BaseModel):
    id: int
    client_id: str | None
    rho: float = Field(description="Share of the active rules the outcome agreed with")
    surprise: bool = Field(description="rho < 1: nothing active anticipated this outcome")
    active_rules: list[str]
    demoted: list[str] = Field(
        default_factory=list,
        description="Principles this experience demoted to working memory as it was recorded "
        "(enough of their last matching experiences contradict them)",
    )


class RecordBatchResult(BaseModel):
    items: list[RecordResult]


class ExperienceRead(BaseModel):
    id: int
    client_id: str | None
    episode: str
    step: int
    action: dict[str, Any]
    outcome: dict[str, Any]
    context: dict[str, Any]
    symbolic_state: dict[str, Any]
    observation: dict[str, Any]
    applied_principles: list[str]
    applied_hypotheses: list[str]
    caused_by: list[int] = Field(description="ids of the experiences this one is blamed on")
    undoes: list[int] = Field(description="ids of the experiences whose effect this reverses")
    consequences: list[int] = Field(
        description="ids of the experiences that blame this one or reverse it"
    )
    eventual_success: bool = Field(
        description="False once it, or an experience it caused (down a chain), failed"
    )
    probe_of: str | None
    rho: float
    surprise: bool
    folded: bool
    folded_into: str | None
    created_at: datetime
