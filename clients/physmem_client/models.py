"""Typed shapes of the HTTP contract (openapi.yaml); a test keeps them in step with it.

Responses ignore fields they do not know, so a newer service does not break an older client.
"""

from __future__ import annotations

from datetime import datetime
from typing import Any, Literal

from pydantic import BaseModel, ConfigDict, Field


class _Response(BaseModel):
    model_config = ConfigDict(extra="ignore")


class _Request(BaseModel):
    model_config = ConfigDict(extra="forbid")


class Action(_Request):
    type: str
    args: dict[str, Any] = Field(default_factory=dict)
    text: str = ""


class Outcome(_Request):
    success: bool
    reward: float | None = None
    fail_tag: str | None = None
    error_code: int | None = None


class Experience(_Request):
    """What a robot reports after one action."""

    client_id: str | None = None
    episode: str
    step: int = 0
    action: Action
    outcome: Outcome
    context: dict[str, Any] = Field(default_factory=dict)
    symbolic_state: dict[str, Any] = Field(default_factory=dict)
    observation: dict[str, Any] = Field(default_factory=dict)
    applied_principles: list[str] = Field(default_factory=list)
    applied_hypotheses: list[str] = Field(default_factory=list)
    # client_ids of earlier experiences of this episode whose action this outcome is blamed on.
    caused_by: list[str] = Field(default_factory=list)
    # client_ids of earlier experiences of this episode whose effect this one reverses.
    undoes: list[str] = Field(default_factory=list)
    # The rule whose probe (Context.probes) this experience took.
    probe_of: str | None = None


class RecordResult(_Response):
    id: int
    client_id: str | None
    rho: float
    surprise: bool
    active_rules: list[str]
    demoted: list[str] = []


class StoredExperience(_Response):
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
    caused_by: list[int] = Field(default_factory=list)
    undoes: list[int] = Field(default_factory=list)
    consequences: list[int] = Field(default_factory=list)
    eventual_success: bool = True
    probe_of: str | None = None
    rho: float
    surprise: bool
    folded: bool
    folded_into: str | None
    created_at: datetime


class TaskCard(_Request):
    name: str
    description: str = ""
    actions: list[str] = Field(default_factory=list)
    key_properties: list[str] = Field(default_factory=list)


class Space(_Response):
    name: str
    task: dict[str, Any]
    config: dict[str, Any]
    episodes_ended: int
    pending_surprises: int
    version: int
    created_at: datetime
    updated_at: datetime


RuleType = Literal["AVOID", "PREFER", "SEQUENCE", "COMPARE", "GENERAL"]


class Arm(_Request):
    label: str = ""
    when: dict[str, Any] = Field(default_factory=dict)
    expect: Literal["failure", "success"]


class RuleDraft(_Request):
    """A rule as an operator writes it (``POST .../principles`` and import)."""

    type: RuleType
    statement: str
    trigger_conditions: str = ""
    evidence: str = ""
    actions: list[str] = Field(default_factory=list)
    when: dict[str, Any] = Field(default_factory=dict)
    expect: Literal["failure", "success"] | None = None
    arms: list[Arm] = Field(default_factory=list)
    confidence: float | None = None
    importance: float = 1.0
    pinned: bool = False
    support: int = 0
    contradict: int = 0
    status: Literal["testing", "refuted", "active", "retired"] | None = None


class RuleChanges(_Request):
    """A partial update (``PATCH``); unset fields stay as they are."""

    statement: str | None = None
    trigger_conditions: str | None = None
    evidence: str | None = None
    actions: list[str] | None = None
    when: dict[str, Any] | None = None
    confidence: float | None = None
    importance: float | None = None
    pinned: bool | None = None
    status: Literal["testing", "promoted", "refuted", "active", "retired"] | None = None


class Rule(_Response):
    id: str
    tier: Literal["hypothesis", "principle"]
    type: RuleType
    statement: str
    trigger_conditions: str
    evidence: str
    actions: list[str]
    when: dict[str, Any]
    expect: Literal["failure", "success"] | None
    arms: list[dict[str, Any]]
    confidence: float
    confidence_tier: Literal["HIGH", "MEDIUM", "LOW"]
    importance: float
    status: str
    pinned: bool
    support: int
    contradict: int
    accuracy: float | None
    recent_resonance: float | None
    reinforcements: int
    evidence_ids: list[int]
    source: str
    version: int
    created_at: datetime
    updated_at: datetime
    probe_due: str | None = None  # why a targeted test of this principle is due, if one is
    etag: str | None = Field(default=None, exclude=True)


class RuleChange(_Response):
    id: int
    rule_id: str
    change: str
    key_id: str | None
    before: dict[str, Any] | None
    after: dict[str, Any] | None
    at: datetime
    imported: bool = False  # came in with an import: key_id and at are the file's


class ServedRule(_Response):
    id: str
    tier: Literal["hypothesis", "principle"]
    type: str
    statement: str
    actions: list[str]
    when: dict[str, Any]
    expect: str | None
    confidence: float
    confidence_tier: Literal["HIGH", "MEDIUM", "LOW"]
    importance: float
    score: float


class Probe(_Response):
    """A principle to test once: take ``action_type`` here although it says otherwise, and
    report the experience with ``probe_of=rule_id``."""

    rule_id: str
    action_type: str
    statement: str
    reason: str


class Context(_Response):
    principles: list[ServedRule]
    hypotheses: list[ServedRule]
    probes: list[Probe] = Field(default_factory=list)
    prompt_block: str
    token_estimate: int


class EpisodeEnd(_Response):
    episode: str
    number: int
    experiences: int
    mean_rho: float | None
    decayed: int
    retired: int
    collected: int
    consolidation_due: bool


class ConsolidationReport(_Response):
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


class RuleRecord(RuleDraft):
    """A rule in an export; a full export (a backup) also carries its id and source."""

    id: str | None = None
    source: str | None = None


class ChangeRecord(_Request):
    rule_id: str
    change: str
    key_id: str | None = None
    before: dict[str, Any] | None = None
    after: dict[str, Any] | None = None
    at: datetime


class Transfer(_Request):
    space: str | None = None
    exported_at: datetime | None = None
    principles: list[RuleRecord] = Field(default_factory=list)
    hypotheses: list[RuleRecord] = Field(default_factory=list)
    history: list[ChangeRecord] = Field(default_factory=list)


class ImportResult(_Response):
    principles: int
    hypotheses: int
    skipped: int
    ids: list[str]


class Stats(_Response):
    space: str
    episodes_ended: int
    pending_surprises: int
    tiers: dict[str, int]
    resonance: list[dict[str, Any]]
    reports: list[ConsolidationReport]
    reflection: dict[str, Any] = Field(default_factory=dict)  # model requests and tokens


class ApiKey(_Response):
    id: str
    prefix: str
    name: str
    role: str
    spaces: list[str] | None
    created_by: str | None
    created_at: datetime
    key: str | None = None
