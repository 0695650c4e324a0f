"""`consolidation.run` and `consolidation.tick`: which spaces are due, and running them."""

from __future__ import annotations

import logging
from dataclasses import dataclass
from datetime import datetime, timedelta

from service.db.base import utcnow
from service.db.session import Database
from service.errors import Conflict
from service.jobs.locks import SpaceLocks
from service.logs import event
from service.metrics import Metrics
from service.models import ConsolidationReport, Space
from service.operations.common import config_of
from service.operations.consolidation import run_cycle
from service.repositories.spaces import SpaceRepository
from service.storage.keyframes import KeyframeStore

log = logging.getLogger("physmem.jobs")


def due(space: Space, now: datetime) -> str | None:
    """Why a space should be consolidated now, or None.

    Surprises are debounced: a space with pending surprises waits until its last cycle is at
    least ``consolidation_tick_seconds`` old. The episode interval needs no debounce.
    """
    config = config_of(space)
    if space.episodes_ended - space.last_consolidated_episode >= (
        config.consolidation_interval_episodes
    ):
        return "interval"
    if space.pending_surprises > 0:
        last = space.last_consolidated_at
        if last is None or now - last >= timedelta(seconds=config.consolidation_tick_seconds):
            return "surprise"
    return None


@dataclass
class Consolidator:
    database: Database
    locks: SpaceLocks
    metrics: Metrics
    keyframes: KeyframeStore | None = None

    def _cycle(self, name: str, trigger: str) -> ConsolidationReport:
        load = self.keyframes.load if self.keyframes is not None else None
        report = run_cycle(self.database, name, trigger, load)
        self.metrics.consolidated(name, trigger, report.details)
        event(
            log,
            "consolidation",
            space=name,
            trigger=trigger,
            clusters=report.clusters,
            drafted=report.drafted,
            promoted=report.promoted,
            refuted=report.refuted,
            demoted=report.demoted,
            ms=round(report.duration_ms, 1),
        )
        return report

    def run(
        self, space_id: int, space_name: str, trigger: str, wait: float
    ) -> ConsolidationReport | None:
        """One cycle under the space's lock; None when another worker holds it."""
        with self.locks.hold(space_id, wait) as held:
            if not held:
                return None
            return self._cycle(space_name, trigger)

    def run_now(self, space_id: int, space_name: str) -> ConsolidationReport:
        report = self.run(space_id, space_name, "manual", wait=60.0)
        if report is None:
            raise Conflict("a consolidation of this space is still running; retry shortly")
        return report

    def tick(self) -> list[ConsolidationReport]:
        """Consolidate every space that is due; a space another replica holds is skipped."""
        with self.database.unit_of_work(write=False) as session:
            now = utcnow()
            todo = [
                (s.id, s.name, reason)
                for s in SpaceRepository(session).all()
                if (reason := due(s, now)) is not None
            ]
        reports: list[ConsolidationReport] = []
        for space_id, name, reason in todo:
            try:
                # Re-check under the lock: another replica may have just run it.
                with self.locks.hold(space_id, 0.0) as held:
                    if not held or not self._still_due(name):
                        continue
                    reports.append(self._cycle(name, reason))
            except Exception:  # one broken space must not starve the others
                log.exception("consolidation of space %s failed", name)
        return reports

    def _still_due(self, name: str) -> bool:
        with self.database.unit_of_work(write=False) as session:
            space = SpaceRepository(session).by_name(name)
            return space is not None and due(space, utcnow()) is not None
