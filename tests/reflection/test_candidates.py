"""The drafter's scorer: what it says a predicate matches is what the rule language says."""

from __future__ import annotations

import random

from physmem_client.predicates import compile_predicate

from service.reflection.base import Case
from service.reflection.candidates import Scorer
from tests.loop.test_gates import _predicate, _state


def test_a_predicate_matches_the_cases_the_rule_language_says() -> None:
    rng = random.Random(11)
    checked = matched = 0
    for _ in range(30):
        population = [Case(i, "insert", _state(rng), rng.random() < 0.5) for i in range(60)]
        scorer = Scorer()
        for _ in range(40):
            when = _predicate(rng)
            test = compile_predicate(when)
            expected = [test(case.state) for case in population]
            bits = scorer.predicate(population, when)
            assert [bool(bits >> i & 1) for i in range(len(population))] == expected, when
            checked += 1
            matched += sum(expected)
    # Neither everything nor nothing: the predicates tell the states apart.
    assert 0.1 * checked * 60 < matched < 0.9 * checked * 60
