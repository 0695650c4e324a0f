"""Context latency against the number of principles, beside /healthz on the same connection.

python -m bench.context_latency [--principles 100,1000,10000] [--experiences 1000,100000]
    [--mix equality|realistic]  (the rule shapes: bench/rule_mix.py)
    [--out bench/results/context_latency.json] [--plot PNG]

With --plot, the figure (context p50 and the /healthz floor against principles, a panel per
number of experiences, a line per mix) is drawn from the rows at --out. With --plot-only, no
server is started: the figure is drawn from the results file as it is.

Each row times the one consolidation that judges the imported rules on every experience
(`cycle_seconds`), and then a later one, after 200 more experiences (`later_cycle_seconds`).
"""

from __future__ import annotations

import argparse
import asyncio
import json
import os
import random
import time
from pathlib import Path
from typing import Any
from urllib.parse import urlencode

import httpx

from bench._http import Connection
from bench._server import percentile, save_results, service
from bench.rule_mix import MIXES, filled_space, state
from bench.rule_mix import experiences as recorded

# The news a later cycle judges, after the first one has judged everything.
LATER_EXPERIENCES = 200


async def _timed_async(base_url: str, key: str, paths: list[str], n: int) -> list[list[float]]:
    connection = Connection(base_url, key)
    spent: list[list[float]] = [[] for _ in paths]
    try:
        for _ in range(n):
            for path, times in zip(paths, spent, strict=True):
                started = time.perf_counter()
                status, _ = await connection.request("GET", path)
                times.append(time.perf_counter() - started)
                if status != 200:
                    raise RuntimeError(f"GET {path}: {status}")
    finally:
        await connection.close()
    return spent


def _timed(client: httpx.Client, paths: list[str], n: int) -> list[list[float]]:
    """Sequential requests on one keep-alive connection, the paths taking turns so that
    whatever else the machine does weighs on each alike. The lean client sends prebuilt
    request lines: the figures are the server's, not a general client's URL and header
    handling (which costs httpx about as much as /healthz takes to answer)."""
    key = client.headers["Authorization"].removeprefix("Bearer ")
    return asyncio.run(_timed_async(str(client.base_url), key, paths, n))


def measure(
    client: httpx.Client, count: int, experiences: int, samples: int, mix: str = "equality"
) -> dict[str, Any]:
    space = f"c{count}-{experiences}-{mix}"
    rng = random.Random(1)
    filled_space(client, space, count, mix, experiences, rng)
    asked = {**state(random.Random(2)), "slot": 7, "target_blocked_by_colors": ["r"]}
    params = {"action_type": "insert", "state": json.dumps(asked)}
    # Memory as a cycle leaves it; the scheduler is off, so no cycle runs while timing.
    started = time.perf_counter()
    client.post(f"/v1/spaces/{space}/consolidate").raise_for_status()
    cycle = time.perf_counter() - started
    path = f"/v1/spaces/{space}/context?{urlencode(params)}"
    _timed(client, [path], 50)  # warm the cache
    context, health = _timed(client, [path, "/healthz"], samples)
    served = client.get(f"/v1/spaces/{space}/context", params=params).json()
    # The cycle tests the imported rules on the experiences: the tiers they are served in.
    tiers = client.get(f"/v1/spaces/{space}/stats").json()["tiers"]
    # A later cycle, after one more batch of news, judges the rules on the news alone.
    more = recorded(rng, LATER_EXPERIENCES, "later")
    client.post(f"/v1/spaces/{space}/experiences", json={"experiences": more}).raise_for_status()
    started = time.perf_counter()
    client.post(f"/v1/spaces/{space}/consolidate").raise_for_status()
    later = time.perf_counter() - started
    return {
        "mix": mix,
        "principles": count,
        "experiences": experiences,
        "context_p50_ms": round(percentile(context, 50) * 1000, 3),
        "context_p99_ms": round(percentile(context, 99) * 1000, 3),
        "healthz_p50_ms": round(percentile(health, 50) * 1000, 3),
        "healthz_p99_ms": round(percentile(health, 99) * 1000, 3),
        "ratio_p50": round(percentile(context, 50) / percentile(health, 50), 2),
        "served": len(served["principles"]),
        "tiers_after_cycle": tiers,
        "cycle_seconds": round(cycle, 2),
        "later_cycle_seconds": round(later, 2),
        "load_average": round(os.getloadavg()[0], 2),
    }


def plot(rows: list[dict[str, Any]], path: str | Path) -> None:
    """Context p50 (solid) and the /healthz p50 on the same connection (dotted) against the
    number of principles, log-scaled: a panel per number of experiences, a colour per mix."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    experiences = sorted({row["experiences"] for row in rows})
    mixes = [mix for mix in MIXES if any(row["mix"] == mix for row in rows)]
    colours = plt.get_cmap("tab10")
    top = max(row["context_p50_ms"] for row in rows) * 1.15
    figure, axes = plt.subplots(
        1, len(experiences), figsize=(4.6 * len(experiences), 3.8), squeeze=False
    )
    for axis, count in zip(axes[0], experiences, strict=True):
        for n, mix in enumerate(mixes):
            line = sorted(
                (row for row in rows if row["mix"] == mix and row["experiences"] == count),
                key=lambda row: row["principles"],
            )
            x = [row["principles"] for row in line]
            axis.plot(
                x,
                [row["context_p50_ms"] for row in line],
                color=colours(n),
                marker="o",
                linewidth=1.8,
                label=f"context, {mix}",
            )
            axis.plot(
                x,
                [row["healthz_p50_ms"] for row in line],
                color=colours(n),
                marker=".",
                linestyle=":",
                linewidth=1.4,
                label=f"/healthz, {mix} run",
            )
        axis.set_xscale("log")
        ticks = sorted({row["principles"] for row in rows})
        axis.set_xticks(ticks, [f"{tick:,}" for tick in ticks])
        axis.minorticks_off()
        axis.set_ylim(0, top)
        axis.set_title(f"{count:,} experiences", fontsize=10)
        axis.set_xlabel("principles imported")
        axis.grid(alpha=0.3)
        axis.legend(fontsize=8, loc="upper left")
    axes[0][0].set_ylabel("p50 latency (ms)")
    figure.suptitle("Context p50 against principles (dotted: /healthz on the same connection)")
    figure.tight_layout()
    Path(path).parent.mkdir(parents=True, exist_ok=True)
    figure.savefig(path, dpi=110)
    plt.close(figure)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--principles", default="100,1000,10000")
    parser.add_argument("--experiences", default="1000")
    parser.add_argument("--samples", type=int, default=500)
    parser.add_argument("--mix", default="equality,realistic", help=f"of {', '.join(MIXES)}")
    parser.add_argument("--out", default="bench/results/context_latency.json")
    parser.add_argument(
        "--space-cache-seconds",
        default="1",
        help="the server's PHYSMEM_SPACE_CACHE_SECONDS; 0 reads the database on every request",
    )
    parser.add_argument("--plot", help="also draw the figure from the rows at --out (PNG)")
    parser.add_argument(
        "--plot-only", action="store_true", help="measure nothing; draw --plot from --out"
    )
    args = parser.parse_args()
    if args.plot_only:
        if not args.plot:
            parser.error("--plot-only needs --plot")
        plot(json.loads(Path(args.out).read_text()), args.plot)
        return
    rows = []
    with (
        service(
            env={
                "PHYSMEM_SPACE_CACHE_SECONDS": args.space_cache_seconds,
                "PHYSMEM_SCHEDULER": "false",
            }
        ) as (url, key, _),
        httpx.Client(
            base_url=url, headers={"Authorization": f"Bearer {key}"}, timeout=3600
        ) as client,
    ):
        for mix in args.mix.split(","):
            for experiences in (int(x) for x in args.experiences.split(",")):
                for count in (int(x) for x in args.principles.split(",")):
                    row = measure(client, count, experiences, args.samples, mix)
                    rows.append(row)
                    print(json.dumps(row), flush=True)
                    save_results(Path(args.out), rows)  # a run cut short keeps its rows
    if args.plot:
        plot(rows, args.plot)


if __name__ == "__main__":
    main()
