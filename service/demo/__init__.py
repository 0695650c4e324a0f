"""`physmem demo`: a service, a simulated robot stacking boxes, and what memory learns."""

from __future__ import annotations

import argparse
import sys
import time
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

import httpx
from physmem_client import MemoryClient
from physmem_client.errors import PhysMemError

from service.demo.run import DemoRun, EpisodeLog, play

EPISODES = 30


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "--episodes",
        type=int,
        default=EPISODES,
        help=f"episodes to play; the physics change halfway (default {EPISODES})",
    )
    parser.add_argument("--seed", type=int, default=1)
    parser.add_argument(
        "--out",
        type=Path,
        default=Path("physmem-demo.png"),
        help="where the PNG goes (default ./physmem-demo.png)",
    )
    parser.add_argument("--database", help="database URL (default a temporary SQLite file)")
    parser.add_argument("--server", help="a running service's URL, instead of starting one")
    parser.add_argument("--key", help="an admin key of --server")
    parser.add_argument("--quiet", action="store_true", help="print only the summary")


@contextmanager
def _service(args: argparse.Namespace) -> Iterator[tuple[str, str]]:
    if args.server:
        yield args.server, args.key
        return
    from physmem_client.launcher import local_service

    with local_service(database_url=args.database) as running:
        yield running


def summary(run: DemoRun) -> str:
    before = [e for e in run.episodes if e.number < run.change_at]
    learned = [e for e in before if run.first_principle and e.number > run.first_principle]
    unlearned = [e for e in before if not run.first_principle or e.number <= run.first_principle]

    def rate(logs: list[EpisodeLog]) -> str:
        attempts = sum(e.attempts for e in logs)
        held = sum(e.held for e in logs)
        return f"{held / attempts:.0%}" if attempts else "n/a"

    first = run.first_principle if run.first_principle is not None else "never"
    return (
        f"summary: first principle after episode {first}; placements held "
        f"{rate(unlearned)} before learning, {rate(learned)} after; "
        f"stale principle demoted after the change: {'yes' if demoted(run) else 'no'}"
    )


def demoted(run: DemoRun) -> bool:
    """Whether a principle served before the change stopped being served after it."""
    before = [e for e in run.episodes if e.number < run.change_at]
    after = [e for e in run.episodes if e.number >= run.change_at]
    return (
        bool(before)
        and any(e.heavy_rule_served for e in before)
        and bool(after)
        and (not after[-1].heavy_rule_served)
    )


def main(args: argparse.Namespace) -> int:
    if args.server and not args.key:
        print("physmem demo: --server needs --key (an admin key of that service)", file=sys.stderr)
        return 2
    say = (lambda _line: None) if args.quiet else print
    started = time.monotonic()
    try:
        with _service(args) as (url, key), MemoryClient(url, key) as memory:
            say(f"physmem demo: service at {url}")
            run = play(memory, args.episodes, args.seed, say)
    except (PhysMemError, httpx.TransportError) as error:
        print(f"physmem demo: {error}", file=sys.stderr)
        return 1
    try:
        from service.demo.plot import draw

        draw(run, args.out)
        say(f"wrote {args.out}")
    except ImportError:
        print("physmem demo: no picture, matplotlib is missing (the `demo` extra)", file=sys.stderr)
    print(f"{summary(run)} ({time.monotonic() - started:.0f} s)")
    return 0
