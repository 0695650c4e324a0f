"""APScheduler inside the service: one interval job that consolidates due spaces."""

from __future__ import annotations

from apscheduler.schedulers.background import BackgroundScheduler

from service.jobs.consolidation import Consolidator


def start(consolidator: Consolidator, tick_seconds: float) -> BackgroundScheduler:
    scheduler = BackgroundScheduler(
        daemon=True, job_defaults={"coalesce": True, "max_instances": 1, "misfire_grace_time": None}
    )
    scheduler.add_job(
        consolidator.tick,
        "interval",
        seconds=tick_seconds,
        id="consolidation.tick",
        name="consolidation.tick",
    )
    scheduler.start()
    return scheduler
