"""`physmem-sim bench`: the brick-insertion benchmark against a real service.

    physmem-sim bench --task brick --difficulty medium --episodes 100 \\
        --conditions none,direct,physmem --seed 1 --out results.json

Without ``--server URL --key K`` it starts a service of its own on a temporary SQLite database.
Cells (difficulty x condition) run in parallel worker processes, each seeded; the same seed
gives the same results.
"""

from __future__ import annotations

import argparse
import json
import multiprocessing
import os
import sys
from collections.abc import Iterator, Sequence
from concurrent.futures import Future, ProcessPoolExecutor
from contextlib import contextmanager
from pathlib import Path
from queue import Empty
from typing import Any

from sim_harness.bricks.generator import DIFFICULTIES
from sim_harness.memory import CONDITIONS
from sim_harness.report import merge, table, token_ratios, write_plots
from sim_harness.runner import Cell, run_cell


def _list(text: str, allowed: Sequence[str], what: str) -> list[str]:
    items = [t.strip() for t in text.split(",") if t.strip()]
    unknown = [t for t in items if t not in allowed]
    if unknown or not items:
        raise argparse.ArgumentTypeError(
            f"unknown {what} {', '.join(unknown) or '(none given)'}; "
            f"choose from {', '.join(allowed)}"
        )
    return items


def parser() -> argparse.ArgumentParser:
    top = argparse.ArgumentParser(prog="physmem-sim", description=__doc__.split("\n")[0])
    commands = top.add_subparsers(dest="command", required=True)
    bench = commands.add_parser("bench", help="run the benchmark and write its results")
    bench.add_argument("--task", default="brick", choices=["brick"])
    bench.add_argument(
        "--difficulty",
        default="medium",
        type=lambda t: _list(t, list(DIFFICULTIES), "difficulty"),
        help="comma-separated: easy, medium, hard",
    )
    bench.add_argument("--episodes", type=int, default=100)
    bench.add_argument(
        "--conditions",
        default="none,direct,physmem",
        type=lambda t: _list(t, CONDITIONS, "condition"),
        help="comma-separated: " + ", ".join(CONDITIONS),
    )
    bench.add_argument("--planner", default="prior", choices=["prior", "oracle", "openai"])
    bench.add_argument("--executor", default="symbolic", choices=["symbolic", "mujoco"])
    bench.add_argument("--seed", type=int, default=1)
    bench.add_argument("--drift-at", type=int, default=None, help="episode where slots turn")
    bench.add_argument("--workers", type=int, default=os.cpu_count() or 1)
    bench.add_argument("--server", default=None, help="a running service (else one is started)")
    bench.add_argument("--key", default=None, help="an admin key of --server")
    bench.add_argument("--out", type=Path, default=Path("results.json"))
    bench.add_argument(
        "--plots", type=Path, default=None, help="folder for PNGs (default: beside --out)"
    )
    bench.add_argument(
        "--param",
        action="append",
        default=[],
        metavar="NAME=VALUE",
        help="override a prior-planner parameter, e.g. compliance=0.8",
    )
    bench.add_argument(
        "--config",
        action="append",
        default=[],
        metavar="NAME=VALUE",
        help="a space config value for the PhysMem conditions, e.g. draft_accuracy=0.7",
    )
    bench.add_argument("--openai-base-url", default=os.environ.get("PHYSMEM_SIM_OPENAI_BASE_URL"))
    bench.add_argument("--openai-model", default=os.environ.get("PHYSMEM_SIM_OPENAI_MODEL"))
    bench.add_argument("--no-progress", action="store_true")
    bench.set_defaults(handler=run_bench)
    report = commands.add_parser("report", help="merge results of several seeds into one table")
    report.add_argument("results", nargs="+", type=Path, help="results.json files of bench")
    report.add_argument("--out", type=Path, default=Path("summary.json"))
    report.set_defaults(handler=run_report)
    return top


def run_report(args: argparse.Namespace) -> int:
    runs = []
    for path in args.results:
        try:
            runs.append(json.loads(path.read_text())["results"])
        except (OSError, ValueError, KeyError) as error:
            raise SystemExit(f"physmem-sim: cannot read {path}: {error}") from error
    merged = merge(runs)
    token_ratios(merged)
    print(table(merged))
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text(json.dumps({"results": merged}, indent=1))
    for path in write_plots(merged, args.out.parent, args.out.stem):
        print(f"plot: {path}")
    return 0


def _params(pairs: Sequence[str]) -> dict[str, float]:
    params: dict[str, float] = {}
    for pair in pairs:
        name, _, value = pair.partition("=")
        try:
            params[name.strip()] = float(value)
        except ValueError as error:
            raise SystemExit(f"physmem-sim: --param {pair!r} is not NAME=NUMBER") from error
    return params


@contextmanager
def _service(args: argparse.Namespace) -> Iterator[tuple[str, str]]:
    if args.server:
        if not args.key:
            raise SystemExit("physmem-sim: --server needs --key")
        yield args.server, args.key
        return
    from sim_harness.local_service import local_service

    with local_service() as running:
        yield running


def _cell(queue: Any, cell: Cell) -> dict[str, Any]:
    return run_cell(cell, lambda n: queue.put((cell.difficulty, cell.condition, n)))


def run_bench(args: argparse.Namespace) -> int:
    if args.planner == "openai" and not (args.openai_base_url and args.openai_model):
        raise SystemExit("physmem-sim: --planner openai needs --openai-base-url and --openai-model")
    if args.executor == "mujoco" and args.drift_at is not None:
        raise SystemExit("physmem-sim: --drift-at runs with the symbolic executor only")
    params = _params(args.param)
    openai = (
        {"base_url": args.openai_base_url, "model": args.openai_model}
        if args.planner == "openai"
        else {}
    )
    with _service(args) as (url, key):
        cells = [
            Cell(
                d,
                c,
                args.episodes,
                args.seed,
                url,
                key,
                args.planner,
                args.executor,
                args.drift_at,
                params,
                openai,
                space_config=_params(args.config),
            )
            for d in args.difficulty
            for c in args.conditions
        ]
        results = _run(cells, max(1, args.workers), not args.no_progress)
    order = {(c.difficulty, c.condition): i for i, c in enumerate(cells)}
    results.sort(key=lambda r: order[(r["difficulty"], r["condition"])])
    token_ratios(results)
    document = {"results": results, "command": " ".join(["physmem-sim", *sys.argv[1:]])}
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text(json.dumps(document, indent=1))
    print(table(results))
    plots = args.plots or args.out.parent
    for path in write_plots(results, plots, args.out.stem):
        print(f"plot: {path}")
    print(f"results: {args.out}")
    return 0


def _run(cells: list[Cell], workers: int, show: bool) -> list[dict[str, Any]]:
    from tqdm import tqdm

    context = multiprocessing.get_context("spawn")
    with context.Manager() as manager:
        queue = manager.Queue()
        bars = {
            (c.difficulty, c.condition): tqdm(
                total=c.episodes,
                desc=f"{c.difficulty:>6} {c.condition:<18}",
                position=i,
                disable=not show,
                leave=True,
                file=sys.stderr,
            )
            for i, c in enumerate(cells)
        }
        with ProcessPoolExecutor(max_workers=min(workers, len(cells)), mp_context=context) as pool:
            futures: list[Future[dict[str, Any]]] = [pool.submit(_cell, queue, c) for c in cells]
            while not all(f.done() for f in futures):
                try:
                    difficulty, condition, n = queue.get(timeout=0.2)
                    bars[(difficulty, condition)].update(n)
                except Empty:
                    pass
            while True:
                try:
                    difficulty, condition, n = queue.get_nowait()
                    bars[(difficulty, condition)].update(n)
                except Empty:
                    break
            for bar in bars.values():
                bar.close()
            return [f.result() for f in futures]


def main(argv: Sequence[str] | None = None) -> int:
    args = parser().parse_args(argv)
    code: int = args.handler(args)
    return code


if __name__ == "__main__":
    raise SystemExit(main())
