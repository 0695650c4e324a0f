"""Bounded load on loopback: robots post experiences while planners read context.

    python -m bench.load [--robots 50] [--planners 10] [--seconds 60] [--url URL]

Starts its own server on a temporary SQLite database unless --url names one (then
PHYSMEM_KEY is the admin key). Stops after --seconds or --max-requests, whichever comes first.
Prints throughput, p50 and p99 per operation and the error count, and writes them as JSON.
"""

from __future__ import annotations

import argparse
import asyncio
import json
import random
import time
from pathlib import Path
from typing import Any

import httpx

from bench._http import Connection
from bench._server import percentile, save_results, service

EPISODE_STEPS = 20

STATES = [
    {
        "action_type": "insert",
        "target_blocked_by_colors": blocked,
        "lying": lying,
        "progress": progress,
    }
    for blocked in ([], ["red"], ["red", "green"])
    for lying in (True, False)
    for progress in (0.0, 0.5)
]


def _prior(n: int) -> dict[str, Any]:
    return {
        "principles": [
            {
                "type": "AVOID",
                "statement": f"Rule {i}: avoid insert when slot {i} is taken.",
                "actions": ["insert"],
                "when": {"key": "slot", "op": "eq", "value": i},
            }
            for i in range(n)
        ]
        + [
            {
                "type": "AVOID",
                "statement": "Avoid insert while the slot is blocked.",
                "actions": ["insert"],
                "when": {"key": "target_blocked_by_colors", "op": "nonempty"},
            }
        ]
    }


async def pace(rate: float, rng: random.Random) -> None:
    """Think time: a client acting ``rate`` times a second (0: as fast as answers come)."""
    if rate > 0:
        await asyncio.sleep(rng.expovariate(rate))


async def timed(
    client: Connection,
    spent: list[float],
    errors: list[str],
    ok: tuple[int, ...],
    method: str,
    path: str,
    body: Any = None,
    params: dict[str, Any] | None = None,
) -> None:
    """One request: its latency goes to ``spent``, anything but an ``ok`` status to errors."""
    started = time.perf_counter()
    try:
        status, _ = await client.request(method, path, body, params)
        if status not in ok:
            errors.append(str(status))
    except (OSError, ValueError) as error:
        errors.append(type(error).__name__)
    spent.append(time.perf_counter() - started)


async def robot(
    client: Connection,
    n: int,
    stop: float,
    budget: list[int],
    seen: dict[str, list[float]],
    errors: list[str],
    rate: float,
) -> None:
    rng = random.Random(n)
    step = episode = 0
    while time.perf_counter() < stop and budget[0] > 0:
        await pace(rate, rng)
        budget[0] -= 1
        state = rng.choice(STATES)
        body = {
            "client_id": f"r{n}-{episode}-{step}",
            "episode": f"r{n}-{episode}",
            "step": step,
            "action": {"type": "insert"},
            "outcome": {"success": not state["target_blocked_by_colors"]},
            "symbolic_state": state,
        }
        await timed(
            client, seen["record"], errors, (200, 201), "POST", "/v1/spaces/load/experiences", body
        )
        step += 1
        if step == EPISODE_STEPS:
            await timed(
                client,
                seen["end"],
                errors,
                (200,),
                "POST",
                f"/v1/spaces/load/episodes/r{n}-{episode}/end",
                {"success": True},
            )
            step, episode = 0, episode + 1


async def planner(
    client: Connection,
    n: int,
    stop: float,
    budget: list[int],
    seen: dict[str, list[float]],
    errors: list[str],
    rate: float,
) -> None:
    rng = random.Random(1000 + n)
    while time.perf_counter() < stop and budget[0] > 0:
        await pace(rate, rng)
        budget[0] -= 1
        state = json.dumps({**rng.choice(STATES), "slot": rng.randrange(400)})
        await timed(
            client,
            seen["context"],
            errors,
            (200,),
            "GET",
            "/v1/spaces/load/context",
            params={"action_type": "insert", "state": state},
        )


async def run(
    url: str,
    key: str,
    robots: int,
    planners: int,
    seconds: float,
    max_requests: int,
    rules: int,
    rate: float,
) -> dict[str, Any]:
    headers = {"Authorization": f"Bearer {key}"}
    with httpx.Client(base_url=url, headers=headers, timeout=60) as setup:
        setup.post("/v1/spaces", json={"name": "load", "task": {"name": "load"}})
        setup.post("/v1/spaces/load/import", json=_prior(rules)).raise_for_status()
    # One keep-alive connection per simulated client, as a robot or a planner would hold.
    clients = [Connection(url, key) for _ in range(robots + planners)]
    seen: dict[str, list[float]] = {"record": [], "end": [], "context": []}
    errors: list[str] = []
    budget = [max_requests]
    started = time.perf_counter()
    stop = started + seconds
    await asyncio.gather(
        *(robot(clients[n], n, stop, budget, seen, errors, rate) for n in range(robots)),
        *(
            planner(clients[robots + n], n, stop, budget, seen, errors, rate)
            for n in range(planners)
        ),
    )
    elapsed = time.perf_counter() - started
    for client in clients:
        await client.close()
    total = sum(len(v) for v in seen.values())
    return {
        "robots": robots,
        "planners": planners,
        "rate_per_client": rate,
        "seconds": round(elapsed, 1),
        "rules": rules + 1,
        "requests": total,
        "throughput_rps": round(total / elapsed, 1),
        "errors": len(errors),
        "error_kinds": sorted(set(errors)),
        "operations": {
            name: {
                "count": len(v),
                "p50_ms": round(percentile(v, 50) * 1000, 2),
                "p99_ms": round(percentile(v, 99) * 1000, 2),
            }
            for name, v in seen.items()
        },
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--robots", type=int, default=50)
    parser.add_argument("--planners", type=int, default=10)
    parser.add_argument("--seconds", type=float, default=60)
    parser.add_argument("--max-requests", type=int, default=1_000_000)
    parser.add_argument("--rules", type=int, default=200)
    parser.add_argument(
        "--rate",
        type=float,
        default=2.0,
        help="requests a second per client; 0 for a closed loop (saturation)",
    )
    parser.add_argument("--url")
    parser.add_argument("--database-url")
    parser.add_argument("--out", default="bench/results/load_rate2.json")
    args = parser.parse_args()
    with service(args.url, args.database_url) as (url, key, _):
        result = asyncio.run(
            run(
                url,
                key,
                args.robots,
                args.planners,
                args.seconds,
                args.max_requests,
                args.rules,
                args.rate,
            )
        )
    result["database"] = (
        "postgresql" if (args.database_url or "").startswith("postgres") else "sqlite"
    )
    out = Path(args.out)
    save_results(out, result)
    print(
        f"{result['requests']} requests in {result['seconds']} s "
        f"({result['throughput_rps']}/s), {result['errors']} errors"
    )
    for name, figures in result["operations"].items():
        print(
            f"  {name:8} n={figures['count']:6}  p50 {figures['p50_ms']:7.2f} ms"
            f"  p99 {figures['p99_ms']:7.2f} ms"
        )


if __name__ == "__main__":
    main()
