"""Clients for the PhysMem memory service."""

from physmem_client.predicates import (
    PredicateError,
    canonical,
    compile_predicate,
    evaluate,
    validate,
)

__all__ = ["PredicateError", "canonical", "compile_predicate", "evaluate", "validate"]
