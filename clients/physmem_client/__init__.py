"""Clients for the PhysMem memory service: robots, planners and operators."""

from physmem_client.client import AsyncMemoryClient, MemoryClient
from physmem_client.episode import Episode
from physmem_client.errors import (
    Conflict,
    Forbidden,
    Invalid,
    NotFound,
    PhysMemError,
    PreconditionFailed,
    TooLarge,
    Unauthorized,
    Unavailable,
)
from physmem_client.models import (
    Action,
    Context,
    Experience,
    Outcome,
    Rule,
    RuleChanges,
    RuleDraft,
    TaskCard,
    Transfer,
)
from physmem_client.outbox import Outbox
from physmem_client.predicates import (
    PredicateError,
    canonical,
    compile_predicate,
    evaluate,
    validate,
)
from physmem_client.prompt import PlannerPrompt, compose, repeated_action_warning
from physmem_client.transport import RetryPolicy

__all__ = [
    "Action",
    "AsyncMemoryClient",
    "Conflict",
    "Context",
    "Episode",
    "Experience",
    "Forbidden",
    "Invalid",
    "MemoryClient",
    "NotFound",
    "Outbox",
    "Outcome",
    "PhysMemError",
    "PlannerPrompt",
    "PreconditionFailed",
    "PredicateError",
    "RetryPolicy",
    "Rule",
    "RuleChanges",
    "RuleDraft",
    "TaskCard",
    "TooLarge",
    "Transfer",
    "Unauthorized",
    "Unavailable",
    "canonical",
    "compile_predicate",
    "compose",
    "evaluate",
    "repeated_action_warning",
    "validate",
]
