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

from sim_harness.ball.report import ball_table, write_ball_plots
from sim_harness.memory import CONDITIONS, SCORED_CONDITIONS
from sim_harness.parts.report import parts_table, write_parts_plots
from sim_harness.report import (
    LEVELS,
    drift,
    halves,
    merge,
    table,
    token_ratios,
    waste,
    write_plots,
)
from sim_harness.runner import Cell, run_cell
from sim_harness.stack.report import stack_table, write_stack_plots
from sim_harness.tasks import TASKS, task_named
from sim_harness.transfer import transfer_table, write_transfer_plot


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
    bench.add_argument("--task", default="brick", choices=list(TASKS))
    bench.add_argument(
        "--difficulty",
        default=None,
        help="comma-separated levels: brick easy, medium (default), hard; "
        "ball the ball: soccer (default), tennis, plastic; parts the tray: standard "
        "(default), ood; stack the stones: seen (default), unseen",
    )
    bench.add_argument("--episodes", type=int, default=100)
    bench.add_argument(
        "--conditions",
        default=None,
        help="comma-separated (brick default none,direct,physmem; ball, parts, stack "
        "none,physmem): "
        + ", ".join(CONDITIONS)
        + "; ball, parts and stack also "
        + ", ".join(c for c in SCORED_CONDITIONS if c not in CONDITIONS),
    )
    bench.add_argument("--planner", default="prior", choices=["prior", "oracle", "openai"])
    bench.add_argument("--executor", default="symbolic", choices=["symbolic", "mujoco"])
    bench.add_argument("--seed", type=int, default=1)
    bench.add_argument(
        "--seeds", default=None, help="comma-separated seeds, one cell each (default: --seed)"
    )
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
    bench.add_argument(
        "--trace", action="store_true", help="ball: keep every step (state, score) in the results"
    )
    bench.add_argument("--no-progress", action="store_true")
    bench.set_defaults(handler=run_bench)
    report = commands.add_parser("report", help="merge results of several seeds into one table")
    report.add_argument("results", nargs="+", type=Path, help="results.json files of bench")
    report.add_argument("--out", type=Path, default=Path("summary.json"))
    report.set_defaults(handler=run_report)
    transfer = commands.add_parser(
        "transfer", help="the transfer table of the scored tasks' out-of-distribution runs"
    )
    transfer.add_argument("results", nargs="+", type=Path, help="results.json files of bench")
    transfer.add_argument("--out", type=Path, default=Path("transfer.txt"))
    transfer.set_defaults(handler=run_transfer)
    return top


def _results(paths: Sequence[Path]) -> list[list[dict[str, Any]]]:
    runs = []
    for path in paths:
        try:
            runs.append(json.loads(path.read_text())["results"])
        except (OSError, ValueError, KeyError) as error:
            raise SystemExit(f"physmem-sim: cannot read {path}: {error}") from error
    return runs


def run_report(args: argparse.Namespace) -> int:
    merged = merge(_results(args.results))
    token_ratios(merged)
    print(table(merged))
    for extra in (halves(merged), *(waste(merged, level) for level in LEVELS), drift(merged)):
        if extra:
            print(f"\n{extra}")
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text(json.dumps({"results": merged}, indent=1))
    for path in write_plots(merged, args.out.parent, args.out.stem):
        print(f"plot: {path}")
    return 0


def run_transfer(args: argparse.Namespace) -> int:
    results = [r for run in _results(args.results) for r in run if "mean_score" in r]
    if not results:
        raise SystemExit("physmem-sim: transfer: no scored-task results in the files given")
    text = transfer_table(results)
    print(text)
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text(text + "\n")
    plot = write_transfer_plot(results, args.out.with_suffix(".png"))
    print(f"table: {args.out}\nplot: {plot}")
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


def _key(cell: Cell) -> tuple[str, str, int]:
    return cell.difficulty, cell.condition, cell.seed


def _cell(queue: Any, cell: Cell) -> dict[str, Any]:
    return run_cell(cell, lambda n: queue.put((*_key(cell), n)))


def _choices(args: argparse.Namespace) -> tuple[list[str], list[str], list[int]]:
    """The task's levels, conditions and seeds the command asks for, checked."""
    task = task_named(args.task)
    try:
        levels = _list(args.difficulty or task.default_level, list(task.levels), "level")
        default = "none,direct,physmem" if task.name == "brick" else "none,physmem"
        wanted = args.conditions or default
        conditions = _list(wanted, list(task.conditions), "condition")
        seeds = [int(s) for s in args.seeds.split(",")] if args.seeds else [args.seed]
    except (argparse.ArgumentTypeError, ValueError) as error:
        raise SystemExit(f"physmem-sim: {args.task}: {error}") from error
    if args.planner not in task.planners:
        raise SystemExit(f"physmem-sim: the {args.task} task has no planner {args.planner!r}")
    return levels, conditions, seeds


def run_bench(args: argparse.Namespace) -> int:
    if args.planner == "openai" and not (args.openai_base_url and args.openai_model):
        raise SystemExit("physmem-sim: --planner openai needs --openai-base-url and --openai-model")
    if args.executor == "mujoco" and args.drift_at is not None:
        raise SystemExit("physmem-sim: --drift-at runs with the symbolic executor only")
    if args.task != "brick" and args.drift_at is not None:
        raise SystemExit("physmem-sim: --drift-at runs with the brick task only")
    levels, conditions, seeds = _choices(args)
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
                seed,
                url,
                key,
                args.planner,
                args.executor,
                args.drift_at,
                params,
                openai,
                space_config=_params(args.config),
                task=args.task,
                trace=args.trace,
            )
            for d in levels
            for c in conditions
            for seed in seeds
        ]
        results = _run(cells, max(1, args.workers), not args.no_progress)
    order = {_key(c): i for i, c in enumerate(cells)}
    results.sort(key=lambda r: order[(r["difficulty"], r["condition"], r["seed"])])
    token_ratios(results)
    document = {"results": results, "command": " ".join(["physmem-sim", *sys.argv[1:]])}
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text(json.dumps(document, indent=1))
    plots = args.plots or args.out.parent
    if args.task == "ball":
        print(ball_table(results))
        written = write_ball_plots(results, plots, args.out.stem)
    elif args.task == "parts":
        print(parts_table(results))
        written = write_parts_plots(results, plots, args.out.stem)
    elif args.task == "stack":
        print(stack_table(results))
        written = write_stack_plots(results, plots, args.out.stem)
    else:
        print(table(results))
        written = write_plots(results, plots, args.out.stem)
    for path in written:
        print(f"plot: {path}")
    print(f"results: {args.out}")
    return 0


def _run(cells: list[Cell], workers: int, show: bool) -> list[dict[str, Any]]:
    from tqdm import tqdm

    context = multiprocessing.get_context("spawn")
    with context.Manager() as manager:
        queue = manager.Queue()
        bars = {
            _key(c): tqdm(
                total=c.episodes,
                desc=f"{c.difficulty:>6} {c.condition:<18}"
                + (f" seed {c.seed}" if len({x.seed for x in cells}) > 1 else ""),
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
                    difficulty, condition, seed, n = queue.get(timeout=0.2)
                    bars[(difficulty, condition, seed)].update(n)
                except Empty:
                    pass
            while True:
                try:
                    difficulty, condition, seed, n = queue.get_nowait()
                    bars[(difficulty, condition, seed)].update(n)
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
