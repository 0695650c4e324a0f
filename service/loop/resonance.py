"""Resonance (the paper's Eq. 1): how well an outcome agreed with the rules that were active."""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from dataclasses import dataclass

from service.loop.rules import Observed, RuleView, consistent

# A rule that predicted something for an experience, and whether the outcome agreed.
Agreement = tuple[RuleView, bool]


@dataclass(frozen=True, slots=True)
class Resonance:
    rho: float
    active: tuple[str, ...]
    agreed: tuple[str, ...]

    @property
    def surprise(self) -> bool:
        return self.rho < 1.0


def verdicts(observed: Observed, rules: Iterable[RuleView]) -> list[Agreement]:
    """The rules among ``rules`` that predict something for this action in this state, each
    with whether the outcome agreed: a rule that says nothing about an experience can be
    neither confirmed nor contradicted by it. The active rules of an experience are the
    verdicts of the rules its client says it applied, else of every served rule."""
    found = []
    for rule in rules:
        ok = consistent(rule, observed)
        if ok is not None:
            found.append((rule, ok))
    return found


def resonance(active: Sequence[Agreement]) -> Resonance:
    """rho = consistent share of the active rules; 0 with none: nothing anticipated it."""
    agreed = tuple(rule.id for rule, ok in active if ok)
    rho = len(agreed) / len(active) if active else 0.0
    return Resonance(rho=rho, active=tuple(rule.id for rule, _ in active), agreed=agreed)
