"""Bounded load on loopback: robots post experiences while planners read context.

    python -m bench.load [--robots 50] [--planners 10] [--seconds 60] [--mix equality|realistic]
        [--url URL[,URL...] | [--database-url URL] [--replicas N]]

Starts its own server on a temporary SQLite database unless --url names one or more (then
PHYSMEM_KEY is the admin key). With --replicas N it starts N `physmem serve` processes on the
one database of --database-url. With several servers, the clients are dealt out among them in
turn (robots and planners alike), so that each takes an equal share of the load.
Stops after --seconds or --max-requests, whichever comes first. Prints throughput, p50 and p99
per operation and the error count, and writes them as JSON.

``--mix equality`` (the default) imports ``slot eq i`` rules and robots report one of twelve
small states; ``--mix realistic`` imports the shapes the induction drafter writes and robots
and planners report the states of bench/rule_mix.py.
"""

from __future__ import annotations

import argparse
import asyncio
import json
import os
import random
import tempfile
import time
from collections.abc import Callable, Iterator, Sequence
from contextlib import ExitStack, contextmanager
from pathlib import Path
from typing import Any

import httpx
from physmem_client.launcher import LocalService

from bench import rule_mix
from bench._http import Connection
from bench._server import ADMIN, percentile, save_results, service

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


def _prior(n: int, mix: str = "equality") -> dict[str, Any]:
    """``n`` rules of the mix and one about a blocked slot."""
    if mix == "realistic":
        return {"principles": rule_mix.principles(n + 1, mix)}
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
    draw: Callable[[random.Random], dict[str, Any]],
) -> None:
    rng = random.Random(n)
    step = episode = 0
    while time.perf_counter() < stop and budget[0] > 0:
        await pace(rate, rng)
        budget[0] -= 1
        state = draw(rng)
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
    draw: Callable[[random.Random], dict[str, Any]],
) -> None:
    rng = random.Random(1000 + n)
    while time.perf_counter() < stop and budget[0] > 0:
        await pace(rate, rng)
        budget[0] -= 1
        state = json.dumps(draw(rng))
        await timed(
            client,
            seen["context"],
            errors,
            (200,),
            "GET",
            "/v1/spaces/load/context",
            params={"action_type": "insert", "state": state},
        )


def _robot_state(mix: str) -> Callable[[random.Random], dict[str, Any]]:
    if mix == "realistic":
        return rule_mix.state
    return lambda rng: rng.choice(STATES)


def _planner_state(mix: str) -> Callable[[random.Random], dict[str, Any]]:
    if mix == "realistic":
        return rule_mix.state
    return lambda rng: {**rng.choice(STATES), "slot": rng.randrange(400)}


async def run(
    urls: list[str],
    key: str,
    robots: int,
    planners: int,
    seconds: float,
    max_requests: int,
    rules: int,
    rate: float,
    mix: str = "equality",
    pids: Sequence[int] = (),
) -> dict[str, Any]:
    headers = {"Authorization": f"Bearer {key}"}
    prior = _prior(rules, mix)["principles"]
    with httpx.Client(base_url=urls[0], headers=headers, timeout=120) as setup:
        setup.post("/v1/spaces", json={"name": "load", "task": {"name": "load"}})
        for start in range(0, len(prior), 5000):
            setup.post(
                "/v1/spaces/load/import", json={"principles": prior[start : start + 5000]}
            ).raise_for_status()
    # One keep-alive connection per simulated client, as a robot or a planner would hold;
    # with several servers, robots and planners are each dealt out among them in turn.
    clients = [Connection(urls[n % len(urls)], key) for n in range(robots)] + [
        Connection(urls[n % len(urls)], key) for n in range(planners)
    ]
    seen: dict[str, list[float]] = {"record": [], "end": [], "context": []}
    errors: list[str] = []
    budget = [max_requests]
    started = time.perf_counter()
    cpu = [cpu_seconds(pid) for pid in pids], time.process_time()
    stop = started + seconds
    robot_state, planner_state = _robot_state(mix), _planner_state(mix)
    await asyncio.gather(
        *(
            robot(clients[n], n, stop, budget, seen, errors, rate, robot_state)
            for n in range(robots)
        ),
        *(
            planner(clients[robots + n], n, stop, budget, seen, errors, rate, planner_state)
            for n in range(planners)
        ),
    )
    elapsed = time.perf_counter() - started
    servers_cpu = sum(cpu_seconds(pid) for pid in pids) - sum(cpu[0])
    generator_cpu = time.process_time() - cpu[1]
    for client in clients:
        await client.close()
    total = sum(len(v) for v in seen.values())
    return {
        "robots": robots,
        "planners": planners,
        "rate_per_client": rate,
        "seconds": round(elapsed, 1),
        "mix": mix,
        "servers": len(urls),
        "rules": len(prior),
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
        # Processor time over the timed run, which the machine's other work does not inflate.
        "servers_cpu_seconds": round(servers_cpu, 2) if pids else None,
        "servers_cpu_ms_per_request": round(servers_cpu / total * 1000, 3) if pids else None,
        "generator_cpu_seconds": round(generator_cpu, 2),
        "load_average": round(os.getloadavg()[0], 2),
    }


def cpu_seconds(pid: int) -> float:
    """User and system time of a process so far (Linux /proc)."""
    fields = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")


@contextmanager
def replicas(database_url: str, count: int) -> Iterator[tuple[list[str], str, list[int]]]:
    """``count`` `physmem serve` processes on one database (started one after the other, so
    that the first has migrated it), sharing a data folder; yields their urls, the key and
    their pids."""
    with tempfile.TemporaryDirectory(prefix="pm-bench-") as tmp, ExitStack() as stack:
        env = {"PHYSMEM_RATE_LIMIT_PER_SECOND": "0", "PHYSMEM_DATA_DIR": str(Path(tmp) / "var")}
        urls, pids = [], []
        for _ in range(count):
            running = LocalService(Path(tmp), database_url, ADMIN, env)
            stack.callback(running.stop)
            running.start(timeout=60)
            assert running.process is not None
            urls.append(running.url)
            pids.append(running.process.pid)
        yield urls, ADMIN, pids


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
    parser.add_argument(
        "--mix", choices=rule_mix.MIXES, default="equality", help="the rules and states"
    )
    parser.add_argument("--url", help="one server or several, separated by commas")
    parser.add_argument("--database-url")
    parser.add_argument(
        "--replicas", type=int, default=1, help="servers to start on --database-url"
    )
    parser.add_argument("--out", default="bench/results/load_rate2.json")
    args = parser.parse_args()
    figures = (
        args.robots,
        args.planners,
        args.seconds,
        args.max_requests,
        args.rules,
        args.rate,
        args.mix,
    )
    if args.replicas > 1:
        if args.url or not args.database_url:
            parser.error("--replicas needs --database-url, and no --url")
        with replicas(args.database_url, args.replicas) as (urls, key, pids):
            result = asyncio.run(run(urls, key, *figures, pids))
    elif args.url:
        key = os.environ.get("PHYSMEM_KEY", ADMIN)
        result = asyncio.run(run(args.url.split(","), key, *figures))
    else:
        with service(None, args.database_url) as (url, key, pid):
            result = asyncio.run(run([url], key, *figures, [pid] if pid else []))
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
