"""Gauges read from the database at scrape time, so every replica reports the same truth."""

from __future__ import annotations

from collections.abc import Collection

from prometheus_client.metrics_core import Metric
from sqlalchemy.orm import Session

from service.metrics import Labels, gauge
from service.repositories.experiences import ExperienceRepository
from service.repositories.rules import RuleRepository
from service.repositories.spaces import SpaceRepository


def gauges(session: Session, spaces: Collection[str] | None = None) -> list[Metric]:
    """The gauges of every space, or only of ``spaces`` (a key scoped to them)."""
    names = {
        i: n for i, n in SpaceRepository(session).names().items() if spaces is None or n in spaces
    }
    experiences: list[tuple[Labels, float]] = [
        ((("space", names[s]),), float(c))
        for s, c in ExperienceRepository(session).counts_all_spaces()
        if s in names
    ]
    rules: list[tuple[Labels, float]] = [
        ((("space", names[s]), ("status", st), ("tier", t)), float(c))
        for s, t, st, c in RuleRepository(session).counts_all_spaces()
        if s in names
    ]
    return [
        gauge("physmem_spaces", "Spaces", [((), float(len(names)))]),
        gauge("physmem_experiences", "Experiences stored per space", experiences),
        gauge("physmem_rules", "Rules per space, tier and status", rules),
    ]
