"""Gauges read from the database at scrape time, so every replica reports the same truth."""

from __future__ import annotations

from sqlalchemy.orm import Session

from service.metrics import Labels, gauge
from service.repositories.experiences import ExperienceRepository
from service.repositories.rules import RuleRepository
from service.repositories.spaces import SpaceRepository


def gauges(session: Session) -> list[str]:
    names = SpaceRepository(session).names()
    experiences: list[tuple[Labels, float]] = [
        ((("space", names.get(s, str(s))),), float(c))
        for s, c in ExperienceRepository(session).counts_all_spaces()
    ]
    rules: list[tuple[Labels, float]] = [
        ((("space", names.get(s, str(s))), ("status", st), ("tier", t)), float(c))
        for s, t, st, c in RuleRepository(session).counts_all_spaces()
    ]
    return [
        *gauge("physmem_spaces", "Spaces", [((), float(len(names)))]),
        *gauge("physmem_experiences", "Experiences stored per space", experiences),
        *gauge("physmem_rules", "Rules per space, tier and status", rules),
    ]
