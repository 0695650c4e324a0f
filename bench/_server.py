"""Start a throwaway `physmem serve` on loopback for a benchmark, or use one given by URL."""

from __future__ import annotations

import json
import os
import tempfile
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any

from physmem_client.launcher import LocalService

ADMIN = "pm_bench_admin_" + "0" * 20


@contextmanager
def service(
    url: str | None = None, database_url: str | None = None, env: dict[str, str] | None = None
) -> Iterator[tuple[str, str, int | None]]:
    """Yields (base url, admin key, server pid or None when the server is not ours)."""
    if url:
        yield url, os.environ.get("PHYSMEM_KEY", ADMIN), None
        return
    with tempfile.TemporaryDirectory(prefix="pm-bench-") as tmp:
        running = LocalService(
            Path(tmp),
            database_url or f"sqlite:///{Path(tmp) / 'bench.db'}",
            ADMIN,
            {"PHYSMEM_RATE_LIMIT_PER_SECOND": "0", **(env or {})},
            workers=int(os.environ.get("PHYSMEM_BENCH_WORKERS", "1")),
        )
        try:
            running.start(timeout=30)
            assert running.process is not None
            yield running.url, ADMIN, running.process.pid
        finally:
            running.stop()


def percentile(values: list[float], q: float) -> float:
    if not values:
        return float("nan")
    ordered = sorted(values)
    index = min(len(ordered) - 1, max(0, round(q / 100 * (len(ordered) - 1))))
    return ordered[index]


def rss_mb(pid: int) -> float:
    for line in Path(f"/proc/{pid}/status").read_text().splitlines():
        if line.startswith("VmRSS:"):
            return int(line.split()[1]) / 1024
    return float("nan")


@contextmanager
def migrated_settings(key: str) -> Iterator[Any]:
    """Settings for an in-process app on a temporary, migrated SQLite database."""
    from service.db.engine import build_engine
    from service.db.migrate import upgrade
    from service.settings import Settings

    with tempfile.TemporaryDirectory() as tmp:
        settings = Settings(
            _env_file=None,
            database_url=f"sqlite:///{tmp}/bench.db",
            admin_key=key,
            data_dir=Path(tmp),
            scheduler=False,
            rate_limit_per_second=0,
        )
        engine = build_engine(settings)
        upgrade(engine)
        engine.dispose()
        yield settings


def save_results(out: str | Path, result: Any) -> None:
    """Write a benchmark's figures as JSON under bench/results/ (or wherever ``out`` says)."""
    path = Path(out)
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps(result, indent=2) + "\n")
