"""Conjunctions the induction drafter tries beside single conditions.

A law may need two conditions (heavy boxes fail on layer 3 or higher) or three (a lift out of
the board works when nothing is above the brick and it went in before its dependencies), and
neither part alone need be pure. Pairs come from the single conditions that shift the outcome
most against the action's base rate; triples from the pairs that shift it most without being
pure, each narrowed by a condition on a third feature. Every conjunction tried is a chance to
be fooled, so each family carries a stricter bar (Bonferroni over its size).
"""

from __future__ import annotations

from collections.abc import Sequence
from itertools import combinations

from service.reflection.base import Brief, Case
from service.reflection.candidates import Candidate, Scorer
from service.reflection.separation import ALPHA, plausibly_pure, right, shift

# Single conditions combined into pairs.
PAIR_POOL = 10
# Impure pairs narrowed by a third condition.
TRIPLE_BEAM = 5


def pairs(
    scorer: Scorer,
    singles: Sequence[Candidate],
    population: Sequence[Case],
    total_failed: int,
    brief: Brief,
) -> list[tuple[Candidate, float]]:
    """Conjunctions of the conditions that shift the outcome most against the base rate,
    tried whether or not a single condition was pure (a law may need two), each with the
    stricter bar that trying many of them calls for."""
    total = len(population)
    base = total_failed / total
    pool = sorted(
        (c for c in singles if brief.min_support <= c.n < total),
        key=lambda c: shift(c, base),
    )[:PAIR_POOL]
    both = [
        (a, b) for a, b in combinations(pool, 2) if a.conditions[0]["key"] != b.conditions[0]["key"]
    ]
    alpha = ALPHA / max(1, len(both))
    return [
        (scorer.score((*left.conditions, *other.conditions), population), alpha)
        for left, other in both
    ]


def triples(
    scorer: Scorer,
    tried_pairs: Sequence[Candidate],
    singles: Sequence[Candidate],
    population: Sequence[Case],
    total_failed: int,
    brief: Brief,
) -> list[tuple[Candidate, float]]:
    """The TRIPLE_BEAM pairs that shift the outcome most but are not pure enough, each
    narrowed by every condition on a third feature. The bar is stricter again by the number
    of triples tried."""
    base = total_failed / len(population)
    beam = sorted(
        (
            c
            for c in tried_pairs
            if c.n >= brief.min_support and not plausibly_pure(right(c), c.n, brief.min_purity)
        ),
        key=lambda c: shift(c, base),
    )[:TRIPLE_BEAM]
    found: dict[tuple[object, ...], Candidate] = {}
    for pair in beam:
        keys = {c["key"] for c in pair.conditions}
        for single in singles:
            if single.conditions[0]["key"] in keys:
                continue
            triple = scorer.score((*pair.conditions, *single.conditions), population)
            if triple.n >= brief.min_support and triple.matched != pair.matched:
                found.setdefault(tuple(sorted(triple.key)), triple)
    alpha = ALPHA / max(1, len(found))
    return [(c, alpha) for c in found.values()]
