"""Consolidation cycles with many served rules: the first, which judges every imported rule on
every experience, and later ones, each after one more batch of news.

    python -m bench.cycle_rules [--principles 10000] [--experiences 3000] [--mix realistic]
                                [--later 3] [--news 200] [--out bench/results/cycle_rules.json]

In-process on a temporary SQLite database, scheduler off, induction drafter, hashing embedder.
The rules are the mix of bench/rule_mix.py and the outcomes are coin flips, so the cycles
rightly demote and refute most of them: that is work the write phase has to do. Each cycle's
report splits read, decide and write.
"""

from __future__ import annotations

import argparse
import json
import os
import random
from pathlib import Path
from typing import Any

from fastapi.testclient import TestClient

from bench._server import migrated_settings, save_results
from bench.rule_mix import MIXES, filled_space
from bench.rule_mix import experiences as recorded
from service.app import create_app
from service.db.engine import build_engine
from service.db.session import Database
from service.operations.consolidation import run_cycle

KEY = "pm_bench_" + "c" * 20
SPACE = "rules"


def _row(kind: str, report: Any) -> dict[str, Any]:
    return {
        "cycle": kind,
        "ms": round(report.duration_ms, 1),
        "read_ms": report.details["read_ms"],
        "decide_ms": report.details["think_ms"],
        "write_ms": report.details["write_ms"],
        "rules_judged": report.details["rules_judged"],
        "promoted": report.promoted,
        "refuted": report.refuted,
        "demoted": report.demoted,
        "drafted": report.drafted,
        "load_average": round(os.getloadavg()[0], 2),
    }


def measure(count: int, experiences: int, mix: str, later: int, news: int) -> dict[str, Any]:
    rng = random.Random(1)
    with migrated_settings(KEY) as settings, TestClient(create_app(settings)) as client:
        client.headers["Authorization"] = f"Bearer {KEY}"
        filled_space(client, SPACE, count, mix, experiences, rng)
        database = Database(build_engine(settings))
        cycles = [_row("first", run_cycle(database, SPACE, "bench"))]
        for n in range(later):
            client.post(
                f"/v1/spaces/{SPACE}/experiences",
                json={"experiences": recorded(rng, news, f"later{n}-")},
            ).raise_for_status()
            cycles.append(_row(f"later {n + 1}", run_cycle(database, SPACE, "bench")))
        database.dispose()
    return {
        "mix": mix,
        "principles": count,
        "experiences": experiences,
        "news_per_later_cycle": news,
        "cycles": cycles,
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--principles", type=int, default=10_000)
    parser.add_argument("--experiences", type=int, default=3_000)
    parser.add_argument("--mix", default="realistic", choices=list(MIXES))
    parser.add_argument("--later", type=int, default=3)
    parser.add_argument("--news", type=int, default=200)
    parser.add_argument("--out", default="bench/results/cycle_rules.json")
    args = parser.parse_args()
    result = measure(args.principles, args.experiences, args.mix, args.later, args.news)
    for row in result["cycles"]:
        print(json.dumps(row), flush=True)
    save_results(Path(args.out), result)


if __name__ == "__main__":
    main()
