"""APScheduler inside the service: consolidation of due spaces, and the keyframe sweep."""

from __future__ import annotations

from collections.abc import Callable

from apscheduler.schedulers.background import BackgroundScheduler

from service.jobs.consolidation import Consolidator


def start(
    consolidator: Consolidator,
    tick_seconds: float,
    sweep: Callable[[], object] | None = None,
    sweep_seconds: float = 600.0,
) -> BackgroundScheduler:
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
    if sweep is not None:
        scheduler.add_job(
            sweep, "interval", seconds=sweep_seconds, id="keyframes.sweep", name="keyframes.sweep"
        )
    scheduler.start()
    return scheduler
