"""Resonance (the paper's Eq. 1): how well an outcome agreed with the rules that were active."""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from dataclasses import dataclass

from service.loop.rules import Observed, RuleView, consistent


@dataclass(frozen=True, slots=True)
class Resonance:
    rho: float
    active: tuple[str, ...]
    agreed: tuple[str, ...]

    @property
    def surprise(self) -> bool:
        return self.rho < 1.0


def active_rules(
    observed: Observed, applied: Sequence[RuleView] | None, served: Iterable[RuleView]
) -> list[RuleView]:
    """The rules that were active for this experience.

    The rules the client says it applied, else every served rule; either way only those that
    predict something for this action in this state, since a rule that says nothing about an
    experience can be neither confirmed nor contradicted by it.
    """
    pool = served if applied is None else applied
    return [rule for rule in pool if consistent(rule, observed) is not None]


def resonance(observed: Observed, active: Sequence[RuleView]) -> Resonance:
    """rho = consistent share of the active rules; 0 with none: nothing anticipated it."""
    agreed = tuple(rule.id for rule in active if consistent(rule, observed))
    rho = len(agreed) / len(active) if active else 0.0
    return Resonance(rho=rho, active=tuple(rule.id for rule in active), agreed=agreed)
