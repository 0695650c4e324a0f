"""Drafters by name."""

from __future__ import annotations

from service.reflection.base import Drafter
from service.reflection.induction import InductionDrafter


def drafter_for(name: str) -> Drafter:
    """The drafter a space asked for; ``induction`` until the others exist."""
    return InductionDrafter()
