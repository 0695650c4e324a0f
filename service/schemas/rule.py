"""Hypotheses and principles: the typed rule of DESIGN section 3."""

from __future__ import annotations

from datetime import datetime
from typing import Annotated, Any, Literal, Self

from physmem_client.predicates import PredicateError, validate
from pydantic import AfterValidator, BaseModel, Field, model_validator

from service.schemas.common import ShallowJSON, Strict
from service.wording import article

RuleType = Literal["AVOID", "PREFER", "SEQUENCE", "COMPARE", "GENERAL"]
Expect = Literal["failure", "success"]
HypothesisStatus = Literal["testing", "promoted", "refuted"]
PrincipleStatus = Literal["active", "retired"]
Tier = Literal["hypothesis", "principle"]

_IMPLIED: dict[str, Expect] = {"AVOID": "failure", "PREFER": "success", "SEQUENCE": "failure"}


def _predicate(value: dict[str, Any]) -> dict[str, Any]:
    try:
        return validate(value)
    except PredicateError as error:
        raise ValueError(str(error)) from None


Predicate = Annotated[
    dict[str, Any],
    AfterValidator(_predicate),
    Field(
        description='{"all": [P]}, {"any": [P]}, {"not": P} or {"key": K, "op": OP, "value": V}; '
        "OP one of eq ne in not_in lt le gt ge contains empty nonempty exists; {} matches all",
        examples=[{"key": "target_blocked_by_colors", "op": "nonempty"}],
    ),
]
ActionList = Annotated[
    list[Annotated[str, Field(min_length=1, max_length=100)]], Field(max_length=50)
]


class Arm(Strict):
    """One side of a COMPARE rule."""

    label: str = Field(default="", max_length=200)
    when: Predicate = Field(default_factory=dict)
    expect: Expect


class RuleCreate(Strict):
    type: RuleType
    statement: str = Field(min_length=1, max_length=2000)
    trigger_conditions: str = Field(default="", max_length=2000)
    evidence: str = Field(default="", max_length=4000)
    actions: ActionList = Field(default_factory=list)
    when: Predicate = Field(default_factory=dict)
    expect: Expect | None = Field(default=None, description="Implied by AVOID, PREFER, SEQUENCE")
    arms: list[Arm] = Field(default_factory=list, max_length=2)
    confidence: float | None = Field(default=None, ge=0, le=1)
    importance: float = Field(default=1.0, gt=0, le=1)
    pinned: bool = False
    support: int = Field(default=0, ge=0, lt=2**31)
    contradict: int = Field(default=0, ge=0, lt=2**31)
    status: Literal["testing", "refuted", "active", "retired"] | None = None

    @model_validator(mode="after")
    def _typed(self) -> Self:
        implied = _IMPLIED.get(self.type)
        if implied is not None:
            if self.expect is not None and self.expect != implied:
                raise ValueError(f"{article(self.type)} rule expects {implied}")
            self.expect = implied
        elif self.type == "GENERAL" and self.expect is not None:
            raise ValueError("a GENERAL rule has no expect: it cannot verify itself")
        elif self.type == "COMPARE" and len(self.arms) != 2:
            raise ValueError("a COMPARE rule carries exactly two arms")
        if self.type != "COMPARE" and self.arms:
            raise ValueError("only COMPARE rules carry arms")
        return self


class RuleUpdate(Strict):
    statement: str | None = Field(default=None, min_length=1, max_length=2000)
    trigger_conditions: str | None = Field(default=None, max_length=2000)
    evidence: str | None = Field(default=None, max_length=4000)
    actions: ActionList | None = None
    when: Predicate | None = None
    confidence: float | None = Field(default=None, ge=0, le=1)
    importance: float | None = Field(default=None, gt=0, le=1)
    pinned: bool | None = None
    status: Literal["testing", "promoted", "refuted", "active", "retired"] | None = Field(
        default=None,
        description="Hypotheses: testing, refuted, or promoted (it becomes a principle). "
        "Principles: active, retired, or testing (demoted back to working memory).",
    )


class RuleRead(BaseModel):
    id: str
    tier: Tier
    type: RuleType
    statement: str
    trigger_conditions: str
    evidence: str
    actions: list[str]
    when: dict[str, Any]
    expect: Expect | None
    arms: list[dict[str, Any]]
    confidence: float
    confidence_tier: Literal["HIGH", "MEDIUM", "LOW"]
    importance: float
    status: str
    pinned: bool
    support: int
    contradict: int
    accuracy: float | None
    recent_resonance: float | None = Field(description="Consistent share of recent matches")
    reinforcements: int = Field(description="Experiences it anticipated exactly (rho = 1)")
    evidence_ids: list[int]
    source: str
    version: int
    created_at: datetime
    updated_at: datetime
    probe_due: str | None = Field(
        default=None,
        description="In listings: why the next context read this principle applies to would "
        "offer it as a probe (a targeted test), or null",
    )


class RuleChangeRead(BaseModel):
    id: int
    rule_id: str
    change: str
    key_id: str | None
    before: dict[str, Any] | None
    after: dict[str, Any] | None
    at: datetime
    imported: bool = Field(
        default=False,
        description="Came in with an import: key_id and at are what the file said, "
        "not a change made in this service",
    )


class RuleRecord(RuleCreate):
    """A rule as ``POST .../principles`` takes it, plus, in a full backup, its id and source."""

    id: str | None = Field(default=None, min_length=1, max_length=32, pattern=r"^[A-Za-z0-9_-]+$")
    source: str | None = Field(default=None, min_length=1, max_length=32)


class ChangeRecord(Strict):
    rule_id: str = Field(min_length=1, max_length=32)
    change: str = Field(min_length=1, max_length=32)
    key_id: str | None = Field(default=None, max_length=32)
    before: ShallowJSON | None = None
    after: ShallowJSON | None = None
    at: datetime


class Transfer(Strict):
    """Export's output and import's input. A plain export carries rules as
    ``POST .../principles`` takes them: prior knowledge for a new deployment. A full one
    (``?full=true``) also carries ids, sources and every history row: a backup."""

    space: str | None = Field(default=None, description="Where an export came from")
    exported_at: datetime | None = None
    principles: list[RuleRecord] = Field(default_factory=list)
    hypotheses: list[RuleRecord] = Field(default_factory=list)
    history: list[ChangeRecord] = Field(default_factory=list)


class ImportResult(BaseModel):
    principles: int
    hypotheses: int
    skipped: int = Field(description="Items that duplicate a rule the space already has")
    ids: list[str]
